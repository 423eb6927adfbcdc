//! Writes the meshes of the 3D view into `assets/` (or another folder): the binary glTF files
//! that `ctsim::recording::assets` embeds, made by `ctsim::recording::assets::generate` for the
//! default vehicle (25 m cars, 2.5 m wheelbase, `TrainDrawing::default()`).
//!
//! ```text
//! cargo run --release --example make_assets -- [FOLDER]
//! ```
//! Prints each file with its size, triangles and bounding box. Run it after changing the
//! generator or the default dimensions, then rebuild (the files are embedded at compile time);
//! `tests/assets.rs` fails while the files and the generator disagree.

use std::path::PathBuf;

use ctsim::recording::assets::{generate, mesh, Asset, AssetGeometry};

fn main() -> anyhow::Result<()> {
    let folder = std::env::args_os().nth(1).map_or_else(
        || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets"),
        PathBuf::from,
    );
    std::fs::create_dir_all(&folder)?;
    let geometry = AssetGeometry::default_vehicle();
    for asset in Asset::ALL {
        let bytes = generate(asset, &geometry);
        let path = folder.join(asset.file_name());
        std::fs::write(&path, &bytes)?;
        let m = mesh(asset, &geometry);
        let (lo, hi) = m.bounds().unwrap_or_default();
        println!(
            "{:<24} {:>6} bytes {:>4} triangles  x {:.3}..{:.3}  y {:.3}..{:.3}  z {:.3}..{:.3} m",
            asset.file_name(),
            bytes.len(),
            m.triangles(),
            lo[0],
            hi[0],
            lo[1],
            hi[1],
            lo[2],
            hi[2]
        );
    }
    Ok(())
}
