//! `v2xgw render` on the bundled occluded crossing: every published road user drawn in the
//! fused colour and every source's set in its own, the true boxes, a plot per published
//! actor; the pictures as headless Chromium shows them; and the images in `docs/images/` are
//! what the command draws (`V2XGW_BLESS=1` rewrites them).

mod common;

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use common::{fused_objects, repo, truth_steps, v2xgw};

const CAPTURE: &str = "fixtures/scenario/occluded_crossing.pcap";
const TRUTH: &str = "fixtures/scenario/occluded_crossing.truth.ndjson";
const CONFIG: &str = "config/v2xgw.toml";
const SCENARIO: &str = "config/scenarios/occluded_crossing.toml";
/// The pictures of `docs/evaluation.md`: the crossing while the PV hides the pedestrian from
/// the ego, and after.
const DOC_ARGS: [&str; 5] = ["--at", "3", "--at", "7", "--window=-15,20,-50,25"];
const DOC_IMAGES: &str = "docs/images/crossing";

/// Fill and outline colours the palette documents (`docs/evaluation.md`).
const FUSED: &str = "#8000AA";
const LOCAL: &str = "#008C3C";
const TRUE_BOX: &str = "#BEBEBE";
const EGO_BOX: &str = "#6E6E6E";

/// The crossing replayed with every source's sets, once per test binary.
fn fused_file() -> &'static Path {
    static FILE: OnceLock<PathBuf> = OnceLock::new();
    FILE.get_or_init(|| {
        let path = std::env::temp_dir().join(format!("v2xgw-render-{}.ndjson", std::process::id()));
        let output = v2xgw(&[
            "replay",
            CAPTURE,
            "--config",
            CONFIG,
            "--per-source-sets",
            "--ndjson",
            path.to_str().expect("utf-8"),
        ]);
        assert!(output.status.success(), "{}", output.stderr);
        path
    })
}

/// `v2xgw render` of the crossing into a fresh directory `name`: the files it printed.
fn rendered(name: &str, extra: &[&str]) -> (PathBuf, Vec<PathBuf>) {
    let out = std::env::temp_dir().join(format!("v2xgw-render-{name}-{}", std::process::id()));
    std::fs::remove_dir_all(&out).ok();
    let fused = fused_file().to_str().expect("utf-8");
    let out_arg = out.to_str().expect("utf-8");
    let mut args = vec![
        "render",
        "--truth",
        TRUTH,
        fused,
        "--out",
        out_arg,
        "--scenario",
        SCENARIO,
    ];
    args.extend_from_slice(extra);
    let output = v2xgw(&args);
    assert!(output.status.success(), "{}", output.stderr);
    let files = output.stdout.lines().map(PathBuf::from).collect();
    (out, files)
}

fn file_names(files: &[PathBuf]) -> Vec<String> {
    files
        .iter()
        .map(|f| f.file_name().unwrap().to_string_lossy().into_owned())
        .collect()
}

/// The `<polygon>` elements of `svg` filled with `colour`.
fn polygons<'a>(svg: &'a str, colour: &str) -> Vec<&'a str> {
    svg.lines()
        .filter(|l| l.starts_with("<polygon") && l.contains(&format!("fill=\"{colour}\"")))
        .collect()
}

/// The first vertex of a `<polygon>` element, px.
fn first_vertex(polygon: &str) -> (u32, u32) {
    let points = polygon.split("points=\"").nth(1).expect("points");
    let (x, rest) = points.split_once(',').expect("x,y");
    let y = rest.split(' ').next().expect("y");
    (x.parse().expect("x"), y.parse().expect("y"))
}

#[test]
fn every_published_road_user_and_every_source_s_set_is_drawn_at_the_chosen_times() {
    let (out, files) = rendered("maps", &["--at", "3", "--at", "7.04"]);
    assert_eq!(
        file_names(&files),
        [
            "scene_003.0s.svg",
            "scene_007.0s.svg",
            "actor_pv.svg",
            "actor_pedestrian.svg",
            "actor_sv.svg"
        ],
        "a map per time (the nearest step), a plot per published actor (the ego is not)"
    );
    let truth = truth_steps(TRUTH);
    let published = fused_objects(&std::fs::read_to_string(fused_file()).expect("fused"));
    for (file, step) in [("scene_003.0s.svg", 30), ("scene_007.0s.svg", 70)] {
        let svg = std::fs::read_to_string(out.join(file)).expect("svg");
        let at: Vec<_> = published
            .iter()
            .filter(|o| o["time_its_ms"].as_f64() == Some(truth[step].timestamp_its_ms as f64))
            .collect();
        assert!(!at.is_empty());
        assert_eq!(
            polygons(&svg, FUSED).len(),
            at.len(),
            "{file}: a fused set per object"
        );
        let local = at
            .iter()
            .flat_map(|o| o["sources"].as_array().unwrap())
            .filter(|s| s["local"] == true)
            .count();
        assert_eq!(
            polygons(&svg, LOCAL).len(),
            local,
            "{file}: the ego's own sets"
        );
        let with_sets = at
            .iter()
            .flat_map(|o| o["sources"].as_array().unwrap())
            .filter(|s| s["sets"].is_object())
            .count();
        let coloured = ["#1F64C8", "#E67800", "#C81E28", LOCAL]
            .iter()
            .map(|c| polygons(&svg, c).len())
            .sum::<usize>();
        assert_eq!(
            coloured, with_sets,
            "{file}: every source's set, in a sender's colour"
        );
        let users = truth[step].road_users.len();
        assert_eq!(
            polygons(&svg, TRUE_BOX).len(),
            users - 1,
            "{file}: the true boxes"
        );
        assert_eq!(polygons(&svg, EGO_BOX).len(), 1, "{file}: the ego's");
        for label in [
            "pedestrian",
            "pv",
            "sv",
            "rsu 2001",
            "1003 (sv)",
            "2001 (rsu)",
            "fused",
        ] {
            assert!(
                svg.contains(&format!("\n{label}\n")),
                "{file}: label {label:?}"
            );
        }
    }
    std::fs::remove_dir_all(&out).ok();
}

/// Chromium's path, or `None` (then the caller skips, unless CI requires it).
fn chromium() -> Option<PathBuf> {
    let found = ["chromium", "chromium-browser", "google-chrome"]
        .iter()
        .find_map(|name| {
            std::env::var_os("PATH").and_then(|paths| {
                std::env::split_paths(&paths)
                    .map(|dir| dir.join(name))
                    .find(|p| p.is_file())
            })
        });
    if found.is_none() && std::env::var_os("V2XGW_REQUIRE_CHROMIUM").is_some() {
        panic!("V2XGW_REQUIRE_CHROMIUM is set but no chromium is on PATH");
    }
    found
}

/// A screenshot: width and height, px, and the pixels as RGB.
struct Image {
    width: u32,
    height: u32,
    rgb: Vec<[u8; 3]>,
}

/// A headless Chromium screenshot of `svg` at its own size, decoded.
fn screenshot(browser: &Path, svg: &Path) -> Image {
    let text = std::fs::read_to_string(svg).expect("svg");
    let size = |name: &str| -> u32 {
        let at = text.find(&format!("{name}=\"")).expect("size") + name.len() + 2;
        text[at..].split('"').next().unwrap().parse().expect("px")
    };
    let (width, height) = (size("width"), size("height"));
    let png = svg.with_extension("png");
    let profile = svg.with_extension("profile");
    let status = std::process::Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--hide-scrollbars",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg(format!("--window-size={width},{height}"))
        .arg(format!("--screenshot={}", png.display()))
        .arg(format!("file://{}", svg.display()))
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .status()
        .expect("run chromium");
    assert!(status.success(), "chromium failed on {}", svg.display());
    let decoder = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(&png).expect("screenshot"),
    ));
    let mut reader = decoder.read_info().expect("png header");
    let mut pixels = vec![0; reader.output_buffer_size().expect("size")];
    let info = reader.next_frame(&mut pixels).expect("png frame");
    let channels = match info.color_type {
        png::ColorType::Rgb => 3,
        png::ColorType::Rgba => 4,
        other => panic!("screenshot in {other:?}"),
    };
    assert_eq!((info.width, info.height), (width, height));
    Image {
        width,
        height,
        rgb: pixels[..info.buffer_size()]
            .chunks(channels)
            .map(|p| [p[0], p[1], p[2]])
            .collect(),
    }
}

/// Whether a pixel within 2 px of (x, y) is within 40 of `colour` in every channel.
fn near(image: &Image, (x, y): (u32, u32), colour: [u8; 3]) -> bool {
    (x.saturating_sub(2)..(x + 3).min(image.width)).any(|px| {
        (y.saturating_sub(2)..(y + 3).min(image.height)).any(|py| {
            let pixel = image.rgb[(py * image.width + px) as usize];
            (0..3).all(|c| pixel[c].abs_diff(colour[c]) <= 40)
        })
    })
}

#[test]
fn chromium_shows_the_sets_where_the_svg_puts_them() {
    let Some(browser) = chromium() else {
        eprintln!("skipped: no chromium on PATH (CI installs it and sets V2XGW_REQUIRE_CHROMIUM)");
        return;
    };
    let (out, files) = rendered("chromium", &["--at", "7"]);
    let scene = out.join("scene_007.0s.svg");
    let svg = std::fs::read_to_string(&scene).expect("svg");
    let image = screenshot(&browser, &scene);
    // Every fused set's outline is purple on screen at its first vertex, and every true
    // box's grey fill at its first corner.
    let fused = polygons(&svg, FUSED);
    assert!(!fused.is_empty());
    for polygon in fused {
        let vertex = first_vertex(polygon);
        assert!(
            near(&image, vertex, [128, 0, 170]),
            "fused outline at {vertex:?}"
        );
    }
    for polygon in polygons(&svg, TRUE_BOX) {
        let corner = first_vertex(polygon);
        assert!(
            near(&image, corner, [190, 190, 190]),
            "true box at {corner:?}"
        );
    }
    // A plot: drawn, with its lines in their colours somewhere.
    let plot = files
        .iter()
        .find(|f| f.ends_with("actor_pedestrian.svg"))
        .expect("pedestrian plot");
    let image = screenshot(&browser, plot);
    let purple = image
        .rgb
        .iter()
        .filter(|p| p[0].abs_diff(128) < 30 && p[1] < 40 && p[2].abs_diff(170) < 30)
        .count();
    assert!(purple > 500, "the fused line: {purple} purple pixels");
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn docs_images_are_what_render_draws() {
    let (out, files) = rendered("docs", &DOC_ARGS);
    let bless = std::env::var_os("V2XGW_BLESS").is_some();
    let docs = repo(DOC_IMAGES);
    if bless {
        std::fs::create_dir_all(&docs).expect("docs/images");
    }
    for file in &files {
        let name = file.file_name().unwrap();
        let drawn = std::fs::read_to_string(file).expect("rendered");
        if bless {
            std::fs::write(docs.join(name), &drawn).expect("bless");
            continue;
        }
        let kept = std::fs::read_to_string(docs.join(name)).unwrap_or_default();
        assert!(
            kept == drawn,
            "{DOC_IMAGES}/{} is not what `v2xgw render` draws now (V2XGW_BLESS=1 rewrites it)",
            name.to_string_lossy()
        );
    }
    let kept = std::fs::read_dir(&docs).expect("docs/images").count();
    assert_eq!(kept, files.len(), "{DOC_IMAGES} holds only rendered files");
    std::fs::remove_dir_all(&out).ok();
}
