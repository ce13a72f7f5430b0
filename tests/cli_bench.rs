//! `raio bench error` end to end on the built-in scene at a small size: the table, the CSV files,
//! the SVG plot and the f64 report, the numbers they must show (adaptive rows included), the
//! area-light rows on the soft-shadow scene, and its errors on bad input.

mod common;

use common::{assert_refused, assert_success, raio, words, write};

/// The rows of error.csv as (section, setting, fields by column name).
fn csv_rows(text: &str) -> Vec<std::collections::HashMap<String, String>> {
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("a header").split(',').collect();
    lines
        .map(|line| {
            header
                .iter()
                .zip(line.splitn(header.len(), ','))
                .map(|(k, v)| (k.to_string(), v.to_string()))
                .collect()
        })
        .collect()
}

fn number(row: &std::collections::HashMap<String, String>, key: &str) -> f64 {
    row[key]
        .parse()
        .unwrap_or_else(|_| panic!("{key} = {:?}", row[key]))
}

#[test]
fn bench_error_writes_the_table_csv_and_plot() {
    let dir = tempfile::tempdir().unwrap();
    let args = words(
        "bench error --width 96 --height 54 --reference-spp 64 --max-spp 16 --row-spp 2 \
         --f64-rays 3000 --reps 2 --out-dir out --quiet",
    );
    let out = raio(&args, dir.path());
    assert_success(&out, "bench error");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("section") && stdout.contains("mean_flip"),
        "{stdout}"
    );
    let folder = dir.path().join("out");
    for file in [
        "error.csv",
        "precision.csv",
        "error.svg",
        "reference.png",
        "f64.png",
    ] {
        assert!(folder.join(file).is_file(), "{file} missing");
    }

    let rows = csv_rows(&std::fs::read_to_string(folder.join("error.csv")).unwrap());
    let section = |s: &str| {
        rows.iter()
            .filter(|r| r["section"] == s)
            .collect::<Vec<_>>()
    };
    let spp = section("spp");
    assert_eq!(
        spp.iter().map(|r| r["spp"].as_str()).collect::<Vec<_>>(),
        ["1", "2", "4", "8", "16"]
    );
    // Noise falls with the sample count: 16 spp has at most 60% of the RMSE of 1 spp.
    assert!(number(spp[4], "rmse") <= 0.6 * number(spp[0], "rmse"));
    // Adaptive anti-aliasing: fewer pixels refined at higher thresholds; at 0 every pixel is, and
    // the image is the 16-spp row's exactly (same samples), for the first pass's rays more.
    let adaptive = section("adaptive");
    assert_eq!(
        adaptive
            .iter()
            .map(|r| r["setting"].as_str())
            .collect::<Vec<_>>(),
        ["T 0.3", "T 0.1", "T 0.03", "T 0.01", "T 0"]
    );
    let refined = |r: &std::collections::HashMap<String, String>| -> u64 {
        r["note"]
            .split(' ')
            .next()
            .unwrap()
            .trim_matches('"')
            .parse()
            .unwrap()
    };
    assert!(adaptive.windows(2).all(|w| refined(w[0]) <= refined(w[1])));
    assert!(refined(adaptive[0]) < refined(adaptive[4]));
    assert!(
        adaptive[4]["note"].contains("5184 of 5184 pixels"),
        "{adaptive:?}"
    );
    assert_eq!(adaptive[4]["rmse"], spp[4]["rmse"]);
    assert_eq!(
        number(adaptive[4], "rays"),
        number(spp[4], "rays") + number(spp[0], "rays")
    );
    assert!(number(adaptive[0], "rays") < number(adaptive[4], "rays"));
    // Every preset builds a BVH that sees the same image.
    let bvh = section("bvh");
    assert_eq!(bvh.len(), 6);
    assert!(
        bvh.iter().all(|r| r["note"].contains("identical")),
        "{bvh:?}"
    );
    // Phong against itself is exact; flat shading is not.
    let shading = section("shading");
    assert_eq!(shading.len(), 3);
    assert_eq!(number(shading[2], "mean_flip"), 0.0);
    assert!(number(shading[0], "rmse") > 0.0);
    // Finer sphere tessellations in the rasterizer come closer to the tracer's exact spheres:
    // the finest tolerance (0.05 px) has under half the RMSE of the coarsest (2 px).
    let raster = section("raster");
    assert_eq!(raster.len(), 6);
    assert!(
        number(raster[5], "rmse") < 0.5 * number(raster[0], "rmse"),
        "{raster:?}"
    );
    // The f32 image against the f64 one: mean FLIP at most 1e-3.
    let f64_rows = section("f64");
    assert_eq!(f64_rows.len(), 2);
    assert!(number(f64_rows[1], "mean_flip") <= 1e-3);

    let precision = std::fs::read_to_string(folder.join("precision.csv")).unwrap();
    let value = |key: &str| -> f64 {
        precision
            .lines()
            .find_map(|l| l.strip_prefix(&format!("{key},")))
            .unwrap_or_else(|| panic!("{key} missing"))
            .parse()
            .unwrap()
    };
    assert!(value("camera_rays") >= 1000.0);
    assert_eq!(value("hit_mismatch"), 0.0);
    assert!(value("rel_t_error_max") <= 1e-5);

    let svg = std::fs::read_to_string(folder.join("error.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("samples per pixel"));
    assert!(svg.contains("BVH build preset") && svg.contains("gouraud"));
    assert!(svg.contains("adaptive threshold"));
}

/// Runs `raio bench error` on soft_shadows.toml with only `section` (and `extra` arguments), and
/// checks its rows: counts 1, 4, 16, 64 at 2 spp, rays growing, the error falling (the last row's
/// below `ratio` of the first's), the plot's series labelled `label`.
fn sample_count_rows(
    dir: &std::path::Path,
    section: &str,
    extra: &[&str],
    label: &str,
    ratio: f64,
) {
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/soft_shadows.toml");
    let mut args = vec!["bench", "error", scene, "--sections", section];
    args.extend(words(
        "--width 64 --height 36 --reference-spp 64 --row-spp 2 --out-dir out --quiet",
    ));
    args.extend_from_slice(extra);
    assert_success(
        &raio(&args, dir),
        &format!("bench error --sections {section}"),
    );
    let folder = dir.join("out");
    let rows = csv_rows(&std::fs::read_to_string(folder.join("error.csv")).unwrap());
    assert_eq!(
        rows.iter()
            .map(|r| r["setting"].as_str())
            .collect::<Vec<_>>(),
        ["1", "4", "16", "64"]
    );
    assert!(
        rows.iter()
            .all(|r| r["section"] == section && r["spp"] == "2")
    );
    // More rays, less noise.
    assert!(
        rows.windows(2)
            .all(|w| number(&w[0], "rays") < number(&w[1], "rays"))
    );
    assert!(
        rows.windows(2)
            .all(|w| number(&w[1], "rmse") <= number(&w[0], "rmse"))
            && number(&rows[3], "rmse") < ratio * number(&rows[0], "rmse"),
        "{rows:?}"
    );
    let svg = std::fs::read_to_string(folder.join("error.svg")).unwrap();
    assert!(svg.contains(label));
}

#[test]
fn bench_error_light_rows_vary_the_area_light_samples() {
    let dir = tempfile::tempdir().unwrap();
    sample_count_rows(dir.path(), "lights", &[], "area-light samples", 0.7);
    // The built-in scene has no area light: refused before anything is rendered.
    let out = raio(&["bench", "error", "--sections", "lights"], dir.path());
    assert_refused(&out, &["no area light"], "lights without an area light");
    assert!(!dir.path().join("bench-error").exists());
}

#[test]
fn bench_error_environment_rows_vary_the_environment_samples() {
    let dir = tempfile::tempdir().unwrap();
    let sky = ["--environment", "0.3,0.35,0.45"];
    // The scene's soft shadows keep some noise of their own at 2 spp.
    sample_count_rows(dir.path(), "environment", &sky, "environment samples", 0.9);
    let out = raio(&["bench", "error", "--sections", "environment"], dir.path());
    assert_refused(&out, &["no environment"], "environment without one");
    assert!(!dir.path().join("bench-error").exists());
}

#[test]
fn bench_error_path_rows_measure_each_series_of_the_path_integrator() {
    let dir = tempfile::tempdir().unwrap();
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/cornell_area.gltf");
    let mut args = vec![
        "bench",
        "error",
        scene,
        "--integrator",
        "path",
        "--sections",
        "path",
    ];
    args.extend(words(
        "--width 24 --height 24 --reference-spp 256 --max-spp 16 --out-dir out --quiet",
    ));
    assert_success(&raio(&args, dir.path()), "bench error --sections path");
    let folder = dir.path().join("out");
    let rows = csv_rows(&std::fs::read_to_string(folder.join("error.csv")).unwrap());
    let series = [
        "path sobol",
        "path independent",
        "path light only",
        "path bsdf only",
        "path no roulette",
    ];
    for name in series {
        let of: Vec<_> = rows.iter().filter(|r| r["section"] == name).collect();
        let spp: Vec<_> = of.iter().map(|r| r["spp"].as_str()).collect();
        assert_eq!(spp, ["1", "4", "16"], "{name}");
        assert!(
            number(of[2], "rmse") < 0.6 * number(of[0], "rmse"),
            "{name}: {of:?}"
        );
    }
    // Without Russian roulette every path runs on: more rays at the same spp.
    let rays = |name: &str| {
        let row = rows
            .iter()
            .find(|r| r["section"] == name && r["spp"] == "16");
        number(row.unwrap(), "rays")
    };
    assert!(rays("path no roulette") > 1.2 * rays("path sobol"));
    let svg = std::fs::read_to_string(folder.join("error.svg")).unwrap();
    assert!(svg.contains("path: no Russian roulette"));
    // The section needs the path integrator: refused before anything is rendered.
    let out = raio(
        &["bench", "error", "--sections", "path", "--out-dir", "x"],
        dir.path(),
    );
    assert_refused(&out, &["--integrator path"], "path rows with Whitted");
    assert!(!dir.path().join("x").exists());
}

#[test]
fn bench_error_rejects_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    for (args, said) in [
        (["--max-spp", "0"].as_slice(), ["at least 1"].as_slice()),
        (&["missing.toml"], &["missing.toml"]),
        (&["--sections", "nonsense"], &[]),
    ] {
        let mut all = vec!["bench", "error"];
        all.extend(args);
        assert_refused(&raio(&all, dir.path()), said, &all.join(" "));
    }
    assert!(
        !dir.path().join("bench-error").exists(),
        "no output on error"
    );
}

#[test]
fn bench_rays_reports_hits_bvh_bytes_and_peak_memory() {
    let dir = tempfile::tempdir().unwrap();
    write(
        dir.path(),
        "quad.toml",
        "[[mesh]]\nshape = \"quad\"\nscale = 2.0\n",
    );
    // Four rays towards −Z: two through the 2 × 2 quad at z = 0, two beside it.
    let origins = [
        [0.0f32, 0.0, 5.0],
        [0.5, -0.5, 5.0],
        [3.0, 0.0, 5.0],
        [0.0, 3.0, 5.0],
    ];
    let mut bytes = 4u32.to_le_bytes().to_vec();
    for o in origins.iter().flatten() {
        bytes.extend_from_slice(&o.to_le_bytes());
    }
    for _ in 0..4 {
        for c in [0.0f32, 0.0, -1.0] {
            bytes.extend_from_slice(&c.to_le_bytes());
        }
    }
    write(dir.path(), "rays.bin", bytes);
    let out = raio(
        &[
            "bench",
            "rays",
            "--mesh",
            "quad.toml",
            "--rays",
            "rays.bin",
            "--json",
            "--reps",
            "3",
        ],
        dir.path(),
    );
    assert_success(&out, "bench rays");
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(json["hits"], 2, "{json}");
    // The build is timed three times like the ray pass: the median, and the cold first build.
    for key in ["build_ms", "first_build_ms", "trace_ms"] {
        assert!(
            json[key].as_f64().is_some_and(|ms| ms > 0.0),
            "{key}: {json}"
        );
    }
    assert_eq!(json["triangles"], 2);
    // One leaf of four triangle lanes (9 coordinate vectors and 4 ids, 32-byte aligned).
    assert_eq!(json["bvh_bytes"], 160, "{json}");
    if cfg!(target_os = "linux") {
        assert!(json["peak_rss_mb"].as_f64().unwrap() > 1.0, "{json}");
    }
}

#[test]
fn bench_rays_runs_with_malloc_asked_for_huge_pages_unless_told_not_to() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "quad.toml", "[[mesh]]\nshape = \"quad\"\n");
    let mut bytes = 1u32.to_le_bytes().to_vec();
    for c in [0.0f32, 0.0, 5.0, 0.0, 0.0, -1.0] {
        bytes.extend_from_slice(&c.to_le_bytes());
    }
    write(dir.path(), "one ray.bin", bytes);
    let huge_pages = |env: &[(&str, &str)]| {
        let args = [
            "bench",
            "rays",
            "--mesh",
            "quad.toml",
            "--rays",
            "one ray.bin",
            "--reps",
            "1",
            "--json",
        ];
        let mut command = common::cli::command(&args, dir.path());
        command
            .env_remove("GLIBC_TUNABLES")
            .env_remove("RAIO_HUGE_PAGES")
            .envs(env.iter().copied());
        let out = command.output().unwrap();
        assert_success(&out, "bench rays");
        let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(json["hits"], 1, "the second run kept the arguments: {json}");
        json["huge_pages"].as_bool().unwrap()
    };
    // Where it applies (Linux, glibc, transparent huge pages not off) raio runs itself again
    // with the tunable; the switch and a user's own setting of the tunable are obeyed.
    let applies = cfg!(all(target_os = "linux", target_env = "gnu"))
        && std::fs::read_to_string("/sys/kernel/mm/transparent_hugepage/enabled")
            .is_ok_and(|modes| !modes.contains("[never]"));
    assert_eq!(huge_pages(&[]), applies);
    assert!(!huge_pages(&[("RAIO_HUGE_PAGES", "0")]));
    assert!(!huge_pages(&[("GLIBC_TUNABLES", "glibc.malloc.hugetlb=0")]));
    assert_eq!(
        huge_pages(&[("GLIBC_TUNABLES", "glibc.malloc.arena_max=2")]),
        applies
    );
}
