//! The shipped configs (the workspace's configs/, with the sample table they read), built
//! into the extension: `gepbot.configs()` lists them and `gepbot.evolve("smoke")` runs one by
//! name outside the source tree.

use std::path::{Path, PathBuf};

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// Each shipped file by its path under configs/ (python/tests/test_install.py checks that the
/// list is the folder's).
pub const SHIPPED: &[(&str, &[u8])] = &[
    (
        "adapt-complex.toml",
        include_bytes!("../../configs/adapt-complex.toml"),
    ),
    (
        "adapt-similar.toml",
        include_bytes!("../../configs/adapt-similar.toml"),
    ),
    (
        "epuck-oa.toml",
        include_bytes!("../../configs/epuck-oa.toml"),
    ),
    (
        "forage-cascaded.toml",
        include_bytes!("../../configs/forage-cascaded.toml"),
    ),
    (
        "forage-energy.toml",
        include_bytes!("../../configs/forage-energy.toml"),
    ),
    (
        "forage-oa.toml",
        include_bytes!("../../configs/forage-oa.toml"),
    ),
    (
        "forage-ug.toml",
        include_bytes!("../../configs/forage-ug.toml"),
    ),
    ("forage.toml", include_bytes!("../../configs/forage.toml")),
    (
        "gap-oa-mg.toml",
        include_bytes!("../../configs/gap-oa-mg.toml"),
    ),
    (
        "khepera-sampled.toml",
        include_bytes!("../../configs/khepera-sampled.toml"),
    ),
    (
        "khepera-wall.toml",
        include_bytes!("../../configs/khepera-wall.toml"),
    ),
    ("le-grid.toml", include_bytes!("../../configs/le-grid.toml")),
    (
        "le-rg-cont-le-ifand.toml",
        include_bytes!("../../configs/le-rg-cont-le-ifand.toml"),
    ),
    (
        "le-rg-cont-le.toml",
        include_bytes!("../../configs/le-rg-cont-le.toml"),
    ),
    (
        "le-rg-cont-mg.toml",
        include_bytes!("../../configs/le-rg-cont-mg.toml"),
    ),
    (
        "le-rg-cont-mgl.toml",
        include_bytes!("../../configs/le-rg-cont-mgl.toml"),
    ),
    (
        "le-rg-cont-rg.toml",
        include_bytes!("../../configs/le-rg-cont-rg.toml"),
    ),
    (
        "multi-out-dd-adapt.toml",
        include_bytes!("../../configs/multi-out-dd-adapt.toml"),
    ),
    (
        "multi-out-dd.toml",
        include_bytes!("../../configs/multi-out-dd.toml"),
    ),
    (
        "multi-out-sensor-adapt.toml",
        include_bytes!("../../configs/multi-out-sensor-adapt.toml"),
    ),
    (
        "multi-out-ug-adapt.toml",
        include_bytes!("../../configs/multi-out-ug-adapt.toml"),
    ),
    (
        "mutation-effect-le.toml",
        include_bytes!("../../configs/mutation-effect-le.toml"),
    ),
    (
        "mutation-effect-mg.toml",
        include_bytes!("../../configs/mutation-effect-mg.toml"),
    ),
    (
        "mutation-effect-rg.toml",
        include_bytes!("../../configs/mutation-effect-rg.toml"),
    ),
    (
        "mutation-effect-ug.toml",
        include_bytes!("../../configs/mutation-effect-ug.toml"),
    ),
    (
        "neural-forage.toml",
        include_bytes!("../../configs/neural-forage.toml"),
    ),
    (
        "neural-grid.toml",
        include_bytes!("../../configs/neural-grid.toml"),
    ),
    (
        "neural-oa.toml",
        include_bytes!("../../configs/neural-oa.toml"),
    ),
    (
        "neural-wall.toml",
        include_bytes!("../../configs/neural-wall.toml"),
    ),
    ("oa-gp.toml", include_bytes!("../../configs/oa-gp.toml")),
    ("oa-ug.toml", include_bytes!("../../configs/oa-ug.toml")),
    (
        "reference.toml",
        include_bytes!("../../configs/reference.toml"),
    ),
    ("rg-grid.toml", include_bytes!("../../configs/rg-grid.toml")),
    (
        "sensor-vel-actions-adapt.toml",
        include_bytes!("../../configs/sensor-vel-actions-adapt.toml"),
    ),
    (
        "sensor-vel-actions.toml",
        include_bytes!("../../configs/sensor-vel-actions.toml"),
    ),
    (
        "sensor-vel-sensor-adapt.toml",
        include_bytes!("../../configs/sensor-vel-sensor-adapt.toml"),
    ),
    (
        "sensor-vel-sensor.toml",
        include_bytes!("../../configs/sensor-vel-sensor.toml"),
    ),
    ("smoke.toml", include_bytes!("../../configs/smoke.toml")),
    (
        "team-dispersion.toml",
        include_bytes!("../../configs/team-dispersion.toml"),
    ),
    (
        "team-forage-coevolved.toml",
        include_bytes!("../../configs/team-forage-coevolved.toml"),
    ),
    (
        "team-forage.toml",
        include_bytes!("../../configs/team-forage.toml"),
    ),
    (
        "wall-cont-mg.toml",
        include_bytes!("../../configs/wall-cont-mg.toml"),
    ),
    (
        "wall-cont-ug.toml",
        include_bytes!("../../configs/wall-cont-ug.toml"),
    ),
    (
        "wall-grid-gp.toml",
        include_bytes!("../../configs/wall-grid-gp.toml"),
    ),
    (
        "wall-grid-mg-compass.toml",
        include_bytes!("../../configs/wall-grid-mg-compass.toml"),
    ),
    (
        "wall-grid-mg.toml",
        include_bytes!("../../configs/wall-grid-mg.toml"),
    ),
    (
        "wall-grid-ug.toml",
        include_bytes!("../../configs/wall-grid-ug.toml"),
    ),
    (
        "samples/example-wall.sample",
        include_bytes!("../../configs/samples/example-wall.sample"),
    ),
    (
        "samples/make_example.py",
        include_bytes!("../../configs/samples/make_example.py"),
    ),
];

/// The shipped config of `name` (with or without `.toml`), if there is one.
fn shipped(name: &str) -> Option<&'static str> {
    let file = if name.ends_with(".toml") {
        name.to_string()
    } else {
        format!("{name}.toml")
    };
    SHIPPED.iter().find(|(f, _)| *f == file).map(|(f, _)| *f)
}

/// A config given by the name of a shipped one (not a path that exists), written with every
/// shipped file into a fresh temporary folder of its own; the path of its TOML there.
pub fn materialize(given: &Path) -> PyResult<Option<PathBuf>> {
    let Some(name) = given.to_str() else {
        return Ok(None);
    };
    if given.exists() || name.contains(std::path::MAIN_SEPARATOR) {
        return Ok(None);
    }
    let Some(file) = shipped(name) else {
        return Ok(None);
    };
    static CALLS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("gepbot-py-configs-{}-{call}", std::process::id()));
    for (f, bytes) in SHIPPED {
        let path = dir.join(f);
        gep_runfile::files::create_parent(&path).map_err(crate::err)?;
        gep_runfile::files::write_new(&path, bytes, &[], false).map_err(crate::err)?;
    }
    Ok(Some(dir.join(file)))
}

/// Removes the folder [`materialize`] wrote `config` into.
pub fn remove(config: &Path) {
    if let Some(dir) = config.parent() {
        let _ = std::fs::remove_dir_all(dir);
    }
}

/// The shipped configs: each name (the file's stem) and its TOML text.
#[pyfunction]
pub fn configs() -> PyResult<std::collections::BTreeMap<String, String>> {
    SHIPPED
        .iter()
        .filter_map(|(f, bytes)| f.strip_suffix(".toml").map(|n| (n, bytes)))
        .map(|(n, bytes)| {
            let text = std::str::from_utf8(bytes)
                .map_err(|e| PyValueError::new_err(format!("configs/{n}.toml: not UTF-8 ({e})")))?;
            Ok((n.to_string(), text.to_string()))
        })
        .collect()
}
