//! The app in a real window under Xvfb: start it on the wall-following scene, play, take a
//! screenshot of the window, and check that it is not blank and that it shows the plots (the
//! colours of run A and run B are there, in the plot area).
//!
//! Needs `xvfb-run` and an OpenGL on the CPU (apt: `xvfb xauth libgl1-mesa-dri libegl1`, which
//! `scripts/test-all` installs); without them the test fails and says what is missing
//! (`cargo test -- --skip app_window` leaves it out).
#![cfg(feature = "gui")]

mod common;

use common::assert_shows_the_plots;
use std::path::Path;
use std::process::Command;

use wtdr_gui::panels::plots::RUN_COLORS;

fn read_png(path: &Path) -> (u32, u32, Vec<[u8; 4]>) {
    let decoder = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(path).expect("screenshot written"),
    ));
    let mut reader = decoder.read_info().expect("a PNG");
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).expect("a PNG frame");
    assert_eq!(info.color_type, png::ColorType::Rgba, "the app writes RGBA");
    let px = buf[..info.buffer_size()]
        .chunks_exact(4)
        .map(|c| [c[0], c[1], c[2], c[3]])
        .collect();
    (info.width, info.height, px)
}

#[test]
fn the_app_window_plays_wall_follow_and_shows_the_plots() {
    let dir = std::env::temp_dir().join(format!("wtdr-app-window-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let runtime = dir.join("xdg");
    std::fs::create_dir_all(&runtime).unwrap();
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&runtime, std::fs::Permissions::from_mode(0o700)).unwrap();
    }
    let shot = dir.join("shot.png");
    let out = Command::new("xvfb-run")
        .args(["-a", "-s", "-screen 0 1280x800x24"])
        .arg(env!("CARGO_BIN_EXE_wtdr"))
        .args([
            "app",
            "--preset",
            "fig12",
            "--play",
            "--after",
            "3",
            "--screenshot",
        ])
        .arg(&shot)
        .env("XDG_RUNTIME_DIR", &runtime)
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .expect("xvfb-run is installed");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (w, h, px) = read_png(&shot);
    // The plots fill the middle of the window (controls on the left); both runs' lines are
    // drawn there in their colours.
    let plots = w as usize / 4..w as usize * 3 / 4;
    assert_shows_the_plots(
        "window",
        (w, h, &px),
        plots,
        &RUN_COLORS.map(|c| c.to_array()),
    );
    let _ = std::fs::remove_dir_all(&dir);
}
