//! The benchmark is `benches/peer.rs`; run it with `cargo bench` in this folder. The library
//! holds what the benchmark links: asn1c's decoder, built by `build.rs` when asn1c is
//! installed.

#[cfg(asn1c)]
extern "C" {
    fn v2xgw_asn1c_decode_cam(bytes: *const u8, len: usize) -> i32;
    fn v2xgw_asn1c_decode_cpm(bytes: *const u8, len: usize) -> i32;
}

/// asn1c's decoder for `name` ("cam" or "cpm1"): true when it decoded the bytes. `None`
/// for the messages asn1c is not built for here, and when asn1c is not installed.
pub fn asn1c_decoder(name: &str) -> Option<fn(&[u8]) -> bool> {
    #[cfg(asn1c)]
    {
        // SAFETY (both): the shim reads `len` bytes from `bytes` and keeps no pointer.
        match name {
            "cam" => Some(|b: &[u8]| unsafe { v2xgw_asn1c_decode_cam(b.as_ptr(), b.len()) } == 1),
            "cpm1" => Some(|b: &[u8]| unsafe { v2xgw_asn1c_decode_cpm(b.as_ptr(), b.len()) } == 1),
            _ => None,
        }
    }
    #[cfg(not(asn1c))]
    {
        let _ = name;
        None
    }
}
