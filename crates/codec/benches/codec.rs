//! Decode / view / encode speed on the exact bytes of `../shared/bench-messages/`, with plain
//! rasn decoding of the same generated types as the baseline in the same run, and the number of
//! heap allocations per decode.
//!
//! `cargo bench -p v2xgw-codec`. The c-its-parser peer lives in `bench/peer` (outside the
//! workspace: it takes minutes to build).

#[path = "../tests/common/shared.rs"]
#[allow(dead_code)]
mod shared;

use std::alloc::{GlobalAlloc, Layout, System};
use std::hint::black_box;
use std::sync::atomic::{AtomicU64, Ordering};

use criterion::{criterion_group, criterion_main, Criterion};
use v2xgw_codec::asn1::{cdd_v2, its_v2};
use v2xgw_codec::{decode, encode, view::view};

/// Counts allocations, to report allocations per decode.
struct CountingAllocator;

static ALLOCATIONS: AtomicU64 = AtomicU64::new(0);

unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

/// Allocations made by one call of `f`.
fn allocations_of(f: impl FnOnce()) -> u64 {
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    f();
    ALLOCATIONS.load(Ordering::Relaxed) - before
}

fn codec(c: &mut Criterion) {
    for name in ["cam", "cpm1", "cpm2"] {
        let Some(bytes) = shared::bench_message(name) else {
            return;
        };
        let message = decode(&bytes).expect("bench message decodes");
        let mut group = c.benchmark_group(name);
        match name {
            "cam" => group.bench_function("rasn_decode", |b| {
                b.iter(|| {
                    rasn::uper::decode::<its_v2::cam_pdu_descriptions::CAM>(black_box(&bytes))
                })
            }),
            "cpm1" => group.bench_function("rasn_decode", |b| {
                b.iter(|| {
                    rasn::uper::decode::<its_v2::cpm_pdu_descriptions::CPM>(black_box(&bytes))
                })
            }),
            _ => group.bench_function("rasn_decode", |b| {
                b.iter(|| {
                    rasn::uper::decode::<cdd_v2::cpm_pdu_descriptions::CollectivePerceptionMessage>(
                        black_box(&bytes),
                    )
                })
            }),
        };
        group.bench_function("decode", |b| b.iter(|| decode(black_box(&bytes))));
        group.bench_function("decode_view", |b| {
            b.iter(|| decode(black_box(&bytes)).map(|m| view(&m)))
        });
        group.bench_function("encode", |b| b.iter(|| encode(black_box(&message))));
        group.finish();
        let decode_allocations = allocations_of(|| {
            black_box(decode(&bytes).ok());
        });
        let view_allocations = allocations_of(|| {
            black_box(view(&message));
        });
        println!(
            "{name}: {} bytes, {decode_allocations} allocations per decode, {view_allocations} per view",
            bytes.len()
        );
    }
}

criterion_group!(benches, codec);
criterion_main!(benches);
