//! Headless UI tests (egui_kittest): the app driven by the inline driver, so every frame is
//! deterministic; each test states a fact of the scene or of the controls.

use device_sim::snapshot::Snapshot;
use egui::{Event, Key, Modifiers, PointerButton, Pos2};
use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use wtdr_gui::app::Tab;
use wtdr_gui::link::{self, Setup};
use wtdr_gui::panels::controls::{buttons, NO_BAND_NOTE, OUTSIDE_BAND, WALL_FOLLOW_FINDINGS};
use wtdr_gui::panels::map::COMPUTE;
use wtdr_gui::session::SceneKind;
use wtdr_gui::App;

fn harness() -> Harness<'static, App> {
    Harness::builder()
        .with_size([1280.0, 900.0])
        .build_ui_state(|ui, app: &mut App| app.show(ui), App::headless())
}

/// The app after its first frame.
fn started() -> Harness<'static, App> {
    let mut h = harness();
    h.run();
    h
}

/// Clicks the widget labelled `label`, then runs the frames that follow.
fn click(h: &mut Harness<'static, App>, label: &str) {
    h.get_by_label(label).click();
    h.run();
}

/// The controller parameters of `wall1d` the session runs.
fn controller(h: &Harness<'static, App>) -> wtdr_core::controller::Params {
    h.state().shared.session().params().wall1d.controller
}

/// Presses (or releases) the primary button at `pos`, then runs the frames that follow.
fn press(h: &mut Harness<'static, App>, pos: Pos2, pressed: bool) {
    h.event(Event::PointerButton {
        pos,
        button: PointerButton::Primary,
        pressed,
        modifiers: Modifiers::NONE,
    });
    h.run();
}

/// Replaces the text of the field labelled `label` by `text` and presses Enter.
fn type_into(h: &mut Harness<'static, App>, label: &str, text: &str) {
    click(h, label);
    h.key_press_modifiers(Modifiers::COMMAND, Key::A);
    h.get_by_label(label).type_text(text);
    h.key_press(Key::Enter);
    h.run();
}

fn click_at(h: &mut Harness<'static, App>, pos: Pos2) {
    h.event(Event::PointerMoved(pos));
    h.run();
    for pressed in [true, false] {
        press(h, pos, pressed);
    }
}

#[test]
fn one_step_advances_time_by_exactly_one_sample_period() {
    let mut h = started();
    // The scene's period as given (the decimal the controller's f32 stands for): times are n·T.
    let period = device_sim::table::f32_decimal(controller(&h).period);
    assert_eq!(h.state().shared.session().time(), 0.0);
    click(&mut h, buttons::STEP);
    assert_eq!(h.state().shared.session().time(), period);
    assert_eq!(h.state().shared.session().runs()[0].history().len(), 1);
    // The right arrow is the same command.
    h.key_press(Key::ArrowRight);
    h.run();
    assert_eq!(h.state().shared.session().time(), 2.0 * period);
    assert!(!h.state().shared.session().playing());
}

#[test]
fn space_plays_and_pauses_and_r_resets() {
    let mut h = started();
    h.key_press(Key::Space);
    h.run_steps(3);
    assert!(h.state().shared.session().playing());
    h.key_press(Key::Space);
    h.run();
    assert!(!h.state().shared.session().playing());
    assert!(h.state().shared.session().time() > 0.0);
    h.key_press(Key::R);
    h.run();
    assert_eq!(h.state().shared.session().time(), 0.0);
}

/// The conventional wall is a sampled spring, `f_d = k x` in contact (eq. (4), fig. 4); WTDR's
/// force is not (eq. (15)): switching method A from one to the other changes what is plotted.
#[test]
fn switching_the_method_changes_what_is_plotted() {
    let mut h = started();
    click(&mut h, "compare with B");
    let k = controller(&h).stiffness as f64;
    let samples = 300;
    h.state_mut().shared.session().advance(samples);
    h.run();
    let force = |h: &Harness<'static, App>, method: &str| -> (Vec<[f64; 2]>, Vec<[f64; 2]>) {
        let drawn = h.state().plots.drawn();
        let get = |suffix: &str| {
            drawn
                .iter()
                .find(|l| l.name == format!("A {method}: {suffix}"))
                .unwrap_or_else(|| {
                    panic!(
                        "no line A {method}: {suffix} in {:?}",
                        drawn.iter().map(|l| &l.name).collect::<Vec<_>>()
                    )
                })
                .points
                .clone()
        };
        (get("device x"), get("f_d"))
    };
    let (x, f) = force(&h, "conventional");
    assert_eq!(f.len(), samples);
    // Tolerance: one encoder count (6.25 nm) times k.
    let tol = 1.1 * k / 1.6e8;
    for (x, f) in x.iter().zip(&f) {
        assert!(
            (f[1] - k * x[1].max(0.0)).abs() <= tol,
            "t = {}: f = {} vs k x = {}",
            x[0],
            f[1],
            k * x[1]
        );
    }
    click(&mut h, "method A");
    click(&mut h, "wtdr");
    assert_eq!(h.state().shared.session().methods()[0].name(), "wtdr");
    h.state_mut().shared.session().advance(samples);
    h.run();
    assert!(h
        .state()
        .plots
        .drawn()
        .iter()
        .all(|l| !l.name.contains("conventional")));
    let (x, f) = force(&h, "wtdr");
    let off = x
        .iter()
        .zip(&f)
        .filter(|(x, f)| (f[1] - k * x[1].max(0.0)).abs() > 100.0 * tol)
        .count();
    assert!(off > 0, "WTDR plotted the conventional spring force");
}

/// Eq. (29): the passive band is 0.3333 kT < b < 3.5796 kT; with the Tustin estimate the
/// implemented renderer has the same band (DESIGN.md), so b = 35 (inside) shows no warning,
/// and b = 5 kT and b = 0.2 kT do.
#[test]
fn a_b_outside_the_band_shows_the_warning() {
    let mut h = started();
    let kt = {
        let c = controller(&h);
        c.stiffness as f64 * c.period as f64
    };
    assert!(h.query_by_label_contains(OUTSIDE_BAND).is_none());
    for ratio in [5.0, 0.2] {
        type_into(&mut h, "wave impedance b", &format!("{}", ratio * kt));
        let b = controller(&h).wave_impedance as f64;
        assert!((b - ratio * kt).abs() < 1e-4 * kt, "b = {b}");
        assert!(
            h.query_by_label_contains(OUTSIDE_BAND).is_some(),
            "no warning at b = {ratio} kT"
        );
    }
    type_into(&mut h, "wave impedance b", &format!("{}", 1.0 * kt));
    assert!(h.query_by_label_contains(OUTSIDE_BAND).is_none());
}

/// The band of the implemented renderer as the panel writes it, from `wtdr-core`'s eq. (13)
/// band of the controller's own parameters.
fn implemented_band_text(
    c: &wtdr_core::controller::Params,
) -> (String, Option<wtdr_core::passivity::Band>) {
    let band = wtdr_core::analysis::implemented_band(&c.renderer_params()).expect("a valid wall");
    let text = match band {
        Some(b) => match b.hi {
            Some(hi) => format!("implemented, eq. (13): {:.3} < b < {:.3} N·s/m", b.lo, hi),
            None => format!("implemented, eq. (13): b > {:.3} N·s/m", b.lo),
        },
        None => "implemented, eq. (13): no b is passive".to_owned(),
    };
    (text, band)
}

/// A damper in the virtual wall changes what the implemented renderer passes (eq. (13) on the
/// renderer with `B`): once B is typed, the panel shows the core's band of the damped wall, and
/// the warning says whether b lies in that band.
#[test]
fn typing_the_wall_damping_shows_the_band_of_the_damped_wall() {
    let mut h = started();
    let (undamped, _) = implemented_band_text(&controller(&h));
    assert!(h.query_by_label_contains(&undamped).is_some(), "{undamped}");
    // B = kT: the size of the band's own scale, large enough to move its edges.
    let kt = {
        let c = controller(&h);
        c.stiffness as f64 * c.period as f64
    };
    type_into(&mut h, "wall damping B", &format!("{kt}"));
    let c = controller(&h);
    assert_eq!(c.wall_damping, kt as f32);
    let (damped, band) = implemented_band_text(&c);
    assert_ne!(damped, undamped, "the core's band does not depend on B");
    assert!(h.query_by_label_contains(&damped).is_some(), "{damped}");
    assert!(h.query_by_label_contains(&undamped).is_none(), "{undamped}");
    let b = c.wave_impedance as f64;
    let inside = band.is_some_and(|band| band.lo < b && band.hi.is_none_or(|hi| b < hi));
    assert_eq!(
        h.query_by_label_contains(OUTSIDE_BAND).is_some(),
        !inside,
        "b = {b}, band {band:?}"
    );
}

#[test]
fn a_typed_value_out_of_range_is_refused_with_a_message() {
    let mut h = started();
    let before = *h.state().shared.session().params();
    type_into(&mut h, "device mass m_d", "-1");
    let m = h.state().shared.message.clone().expect("a message");
    assert!(
        m.error && m.text.contains("refused") && m.text.contains("mass"),
        "{m:?}"
    );
    assert!(h.query_by_label_contains("refused").is_some());
    assert_eq!(*h.state().shared.session().params(), before);
    type_into(&mut h, "sample period T", "abc");
    let m = h.state().shared.message.clone().expect("a message");
    assert!(m.error && m.text.contains("not a number"), "{m:?}");
    assert_eq!(*h.state().shared.session().params(), before);
    // The app still runs.
    click(&mut h, buttons::STEP);
    assert!(h.state().shared.session().time() > 0.0);
}

/// The app on the map tab after a click on Compute, for a map of `size` cells with short runs
/// (the click's frame has run).
fn map_computing(size: [usize; 2]) -> Harness<'static, App> {
    let mut h = harness();
    h.state_mut().map.size = size;
    h.state_mut().map.duration = 0.05;
    h.state_mut().tab = Tab::Map;
    h.run();
    h.get_by_label(COMPUTE).click();
    h.step();
    h
}

#[test]
fn clicking_a_map_cell_loads_its_parameters() {
    let mut h = map_computing([3, 2]);
    for _ in 0..20 {
        h.step();
        if h.state().map.job().is_some_and(|j| j.finished()) {
            break;
        }
    }
    h.run();
    assert_eq!(h.state().map.job().unwrap().progress(), (6, 6));
    // The x axis is b/(kT), log-spaced from 0.1 to 10; the y axis the device mass, log-spaced
    // from 0.002 kg to 5 kg: cell (2, 0) is b = 10 kT and m_d = 0.002 kg.
    let (i, j) = (2, 0);
    let (x_want, y_want) = (
        0.1 * 100f64.powf(i as f64 / 2.0),
        0.002 * (5.0f64 / 0.002).powf(j as f64),
    );
    let rect = h.state().map.cell_rect(i, j).expect("the map is laid out");
    click_at(&mut h, rect.center());
    let s = h.state().shared.session();
    let p = s.params().wall1d;
    let kt = p.controller.stiffness as f64 * p.controller.period as f64;
    assert!(
        (p.controller.wave_impedance as f64 / kt - x_want).abs() < 1e-6 * x_want,
        "{p:?}"
    );
    assert!((p.mass - y_want).abs() < 1e-12, "{p:?}");
}

fn handle(h: &Harness<'static, App>) -> glam::DVec2 {
    match h.state().shared.session().runs()[0].snapshot() {
        Snapshot::WallFollow(s) => s.handle,
        other => panic!("not the two-link scene: {other:?}"),
    }
}

/// Presses the primary button in the top view at plane point `from` and drags to `target` in
/// ten frames, calling `each` after each one; the button stays down. Returns the screen point
/// reached.
fn drag_in_top_view(
    h: &mut Harness<'static, App>,
    from: glam::DVec2,
    target: glam::DVec2,
    each: impl Fn(&mut Harness<'static, App>, usize),
) -> Pos2 {
    let view = h.state().top_view.view().expect("the top view is drawn");
    let (from, to) = (view.to_screen(from), view.to_screen(target));
    h.event(Event::PointerMoved(from));
    h.run();
    press(h, from, true);
    for k in 1..=10 {
        h.event(Event::PointerMoved(from + (to - from) * (k as f32 / 10.0)));
        h.step();
        each(h, k);
    }
    to
}

/// The mouse is the hand: dragging sets the target of the scene's hand spring-damper, which
/// pulls the handle there. The brakes are passive (they only resist motion), so away from the
/// wall nothing holds the handle back: it ends near the pointer, far from where the scripted
/// hand (which presses toward the wall) would have taken it.
#[test]
fn a_mouse_drag_in_the_top_view_moves_the_two_link_handle() {
    let mut h = started();
    click(&mut h, "fig14");
    let period = h.state().shared.session().period();
    let start = handle(&h);
    let target = glam::DVec2::new(0.02, 0.12);
    let to = drag_in_top_view(&mut h, start, target, |_, _| {});
    let set = h
        .state()
        .shared
        .session()
        .hand_target()
        .expect("the drag sets the hand target");
    // The pointer maps back to the plane to within a pixel.
    assert!(
        (set - target).length() < 2.0 / 200.0,
        "target {set} vs {target}"
    );
    h.state_mut()
        .shared
        .session()
        .advance((1.0 / period).round() as usize);
    h.step();
    let moved = handle(&h);
    assert!(
        (moved - set).length() < 0.25 * (start - set).length(),
        "handle {start} -> {moved}, target {set}"
    );
    press(&mut h, to, false);
    assert_eq!(h.state().shared.session().hand_target(), None);
}

/// A new `b` keeps the run going (device-sim retunes it live; the core zeroes the waves); a new
/// period changes the state's shape, so both runs restart from the start, with a notice.
#[test]
fn parameters_change_live_where_the_scene_allows_it_and_otherwise_reset_with_a_notice() {
    let mut h = started();
    h.state_mut().shared.session().advance(100);
    h.run();
    let t = h.state().shared.session().time();
    assert!(t > 0.0);
    type_into(&mut h, "wave impedance b", "20");
    assert_eq!(h.state().shared.session().time(), t, "b changed live");
    assert!(h.state().shared.message.as_ref().is_none_or(|m| !m.error));
    type_into(&mut h, "sample period T", "0.5");
    let s = h.state().shared.session();
    assert_eq!(s.time(), 0.0);
    assert!(s.runs().iter().all(|r| r.history().is_empty()));
    drop(s);
    let m = h.state().shared.message.clone().expect("a notice");
    assert!(!m.error && m.text.contains("restarted"), "{m:?}");
    assert!(h.query_by_label_contains("restarted").is_some());
}

/// The CSV of a run has the columns of `wtdr scene` (the scene's table: `t`, then the scene's
/// columns in order) and one row per sample done.
#[test]
fn save_csv_writes_each_run_with_the_scene_columns() {
    let dir = std::env::temp_dir().join(format!("wtdr-gui-csv-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut h = harness();
    h.state_mut().export_dir = dir.clone();
    h.run();
    h.state_mut().shared.session().advance(25);
    click(&mut h, "Save CSV");
    let mut want = vec!["t"];
    want.extend(device_sim::wall1d::COLUMNS);
    for name in ["wtdr-wall1d-A-conventional.csv", "wtdr-wall1d-B-wtdr.csv"] {
        let text = std::fs::read_to_string(dir.join(name)).expect("the CSV was written");
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        assert_eq!(header, want, "{name}");
        assert_eq!(lines.count(), 25, "{name}");
    }
    // Written through a temporary name and renamed: nothing else is left in the folder.
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        ["wtdr-wall1d-A-conventional.csv", "wtdr-wall1d-B-wtdr.csv"]
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// A screenshot is written as a PNG that decodes to the very pixels given, through a temporary
/// name: the folder holds the final name alone.
#[test]
fn a_screenshot_png_decodes_to_its_pixels() {
    let dir = std::env::temp_dir().join(format!("wtdr-gui-png-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("shot.png");
    let rgba = [255u8, 0, 0, 255, 0, 0, 255, 128];
    wtdr_gui::export::write_png(&path, [2, 1], &rgba).unwrap();
    let decoder = png::Decoder::new(std::fs::File::open(&path).unwrap());
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!((info.width, info.height), (2, 1));
    assert_eq!(&buf[..info.buffer_size()], &rgba);
    let names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, ["shot.png"]);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Every text the last frame painted.
fn painted_texts(h: &Harness<'static, App>) -> Vec<String> {
    fn walk(shape: &egui::Shape, out: &mut Vec<String>) {
        match shape {
            egui::Shape::Text(t) => out.push(t.galley.text().to_owned()),
            egui::Shape::Vec(v) => v.iter().for_each(|s| walk(s, out)),
            _ => {}
        }
    }
    let mut out = Vec::new();
    for c in &h.output().shapes {
        walk(&c.shape, &mut out);
    }
    out
}

/// The hover read-out (time in s and the value with its unit) follows the pointer over a plot
/// and is gone as soon as the pointer leaves the plot, to another panel or out of the window.
#[test]
fn the_hover_read_out_shows_over_a_plot_and_goes_when_the_pointer_leaves() {
    let mut h = started();
    click(&mut h, "fig5");
    for _ in 0..3 {
        click(&mut h, buttons::STEP);
    }
    let rect = h
        .state()
        .plots
        .plot_rect("position")
        .expect("the position plot is drawn");
    let read_out = |h: &Harness<'static, App>| {
        painted_texts(h)
            .iter()
            .any(|t| t.contains("t = ") && t.ends_with(" m"))
    };
    h.event(Event::PointerMoved(rect.center()));
    h.run();
    assert!(
        read_out(&h),
        "no read-out over the plot: {:?}",
        painted_texts(&h)
    );
    let controls = h.get_by_label(buttons::STEP).rect().center();
    h.event(Event::PointerMoved(controls));
    h.run();
    assert!(
        !read_out(&h),
        "the read-out stayed after the pointer moved to the controls"
    );
    h.event(Event::PointerMoved(rect.center()));
    h.run();
    assert!(read_out(&h));
    h.event(Event::PointerGone);
    h.run();
    assert!(
        !read_out(&h),
        "the read-out stayed after the pointer left the window"
    );
}

/// In a plot of two quantities of one run (the handle's and the environment's position), the
/// two lines are told apart by more than a shade: one is solid and the other dashed, and the
/// legend above the plot names each, drawn in the same style.
#[test]
fn the_two_lines_of_a_run_in_one_plot_differ_in_style() {
    use egui_plot::LineStyle;
    use wtdr_gui::panels::plots::{line_look, RUN_COLORS};
    let mut h = started();
    click(&mut h, "fig12");
    click(&mut h, buttons::STEP);
    let drawn = h.state().plots.drawn().to_vec();
    let pos: Vec<_> = drawn
        .iter()
        .filter(|l| l.plot == "normal position" && l.run == 0)
        .collect();
    assert_eq!(pos.len(), 2, "handle and environment of run A");
    let looks: Vec<_> = pos
        .iter()
        .map(|l| line_look(RUN_COLORS[l.run], l.index, true))
        .collect();
    assert!(matches!(looks[0].2, LineStyle::Solid));
    assert!(matches!(looks[1].2, LineStyle::Dashed { .. }));
    assert_ne!(looks[0].0, looks[1].0);
    for run in RUN_COLORS {
        assert_ne!(
            line_look(run, 0, false).0,
            line_look(run, 1, false).0,
            "light theme"
        );
    }
    let texts = painted_texts(&h);
    for l in &pos {
        assert!(
            texts.iter().any(|t| t == l.quantity),
            "legend lacks {}",
            l.quantity
        );
    }
}

/// A map sweep never holds up a frame: without threads it computes a bounded slice of cells
/// per frame and shows how far it got; Cancel stops it and keeps the cells done.
#[test]
fn a_map_sweep_runs_in_slices_with_progress_and_cancel_stops_it() {
    use wtdr_gui::panels::map::CANCEL;
    let mut h = map_computing([8, 6]);
    h.step();
    let (done, n) = h.state().map.job().expect("a sweep runs").progress();
    assert_eq!(n, 48);
    assert!(0 < done && done < n, "{done} of {n} cells after two frames");
    let shown = format!("{done}/{n} cells");
    assert!(
        painted(&h, &shown),
        "the progress bar shows {shown}: {:?}",
        painted_texts(&h)
    );
    // A user's press and release come in separate frames.
    let at_cancel = h.get_by_label(CANCEL).rect().center();
    h.event(Event::PointerMoved(at_cancel));
    h.step();
    for pressed in [true, false] {
        h.event(Event::PointerButton {
            pos: at_cancel,
            button: PointerButton::Primary,
            pressed,
            modifiers: Modifiers::NONE,
        });
        h.step();
    }
    let at = h.state().map.job().unwrap().progress().0;
    for _ in 0..10 {
        h.step();
    }
    let job = h.state().map.job().unwrap();
    assert!(
        job.cancelled() && job.finished(),
        "{:?} {} {}",
        job.progress(),
        job.cancelled(),
        job.finished()
    );
    assert_eq!(job.progress().0, at, "no cell after the cancel");
    assert!(at < n);
    assert!(painted(&h, &format!("cancelled at {at}/{n}")));
    assert!(h.query_by_label(COMPUTE).is_some(), "a new sweep can start");
}

fn painted(h: &Harness<'static, App>, text: &str) -> bool {
    painted_texts(h).iter().any(|t| t.contains(text))
}

/// The top view names each brake's state (holding, slipping, released) as the scene reports it,
/// for both runs, below the base where both brakes sit.
#[test]
fn the_top_view_shows_each_brake_state_the_scene_reports() {
    use wtdr_gui::panels::top_view::brake_name;
    let mut h = started();
    click(&mut h, "fig12");
    for _ in 0..50 {
        h.key_press(Key::ArrowRight);
    }
    h.run();
    let want: Vec<String> = {
        let s = h.state().shared.session();
        s.runs()
            .iter()
            .enumerate()
            .flat_map(|(i, run)| {
                let Snapshot::WallFollow(snap) = run.snapshot() else {
                    panic!("fig12 is the two-link scene")
                };
                let ab = if i == 0 { "A" } else { "B" };
                snap.brakes
                    .iter()
                    .enumerate()
                    .map(move |(k, st)| format!("{ab} brake {}\n{}\n", k + 1, brake_name(*st)))
                    .collect::<Vec<_>>()
            })
            .collect()
    };
    assert_eq!(want.len(), 4);
    for w in &want {
        assert!(
            painted(&h, w),
            "top view lacks {w:?}: {:?}",
            painted_texts(&h)
        );
    }
}

/// One click loads a preset of `device-sim`, the very parameters `wtdr reproduce` runs: the
/// scenes of figs. 5, 9a, 9b, 12 and 14, and the stability-map corners, with the preset's
/// method as run A.
#[test]
fn one_click_loads_each_preset_of_device_sim() {
    use device_sim::presets::{self, PresetScene};
    let all = presets::all();
    for fig in ["fig5", "fig9a", "fig9b", "fig12", "fig14"] {
        assert!(all.iter().any(|p| p.name == fig), "no preset {fig}");
    }
    assert!(all.len() > 5, "no stability-map corner among the presets");
    let mut h = started();
    for p in &all {
        click(&mut h, p.name);
        let s = h.state().shared.session();
        let params = *s.params();
        let method_a = s.methods()[0].name();
        drop(s);
        match p.scene {
            PresetScene::Wall1d(w) => {
                assert_eq!(params.kind.name(), "wall1d", "{}", p.name);
                assert_eq!(params.wall1d, w, "{}", p.name);
                assert_eq!(method_a, w.method.name(), "{}", p.name);
            }
            PresetScene::WallFollow(w) => {
                assert_eq!(params.kind.name(), "wall_follow", "{}", p.name);
                assert_eq!(params.wall_follow, w, "{}", p.name);
                assert_eq!(
                    method_a,
                    format!("{:?}", w.method).to_lowercase(),
                    "{}",
                    p.name
                );
            }
        }
    }
}

/// Each command's tooltip names its key, and the key does what the button does: Space plays,
/// the right arrow steps one sample, R resets.
#[test]
fn the_tooltips_name_the_keyboard_shortcuts() {
    let mut h = started();
    for (button, key) in [
        (buttons::PLAY, "(Space)"),
        (buttons::STEP, "(Right arrow)"),
        (buttons::RESET, "(R)"),
    ] {
        h.get_by_label(button).hover();
        // Past egui's tooltip delay (0.5 s) at the harness's frame step.
        for _ in 0..60 {
            h.step();
        }
        assert!(
            painted(&h, key),
            "hovering {button} shows no tooltip with {key}: {:?}",
            painted_texts(&h)
        );
    }
    let period = device_sim::table::f32_decimal(controller(&h).period);
    h.key_press(Key::ArrowRight);
    h.run();
    assert_eq!(h.state().shared.session().time(), period);
    h.key_press(Key::R);
    h.run();
    assert_eq!(h.state().shared.session().time(), 0.0);
    h.key_press(Key::Space);
    h.run();
    assert!(h.state().shared.session().playing());
}

/// The speed control scales simulated time against wall time: over the same frames, "10×
/// slower" advances a tenth of what "real time" does (to within one sample of each).
#[test]
fn the_speed_control_scales_simulated_time() {
    let dt: f32 = 1.0 / 60.0;
    let mut h = Harness::builder()
        .with_size([1280.0, 900.0])
        .with_step_dt(dt)
        .build_ui_state(|ui, app: &mut App| app.show(ui), App::headless());
    h.run();
    click(&mut h, "fig5");
    let period = controller(&h).period as f64;
    let advance = |h: &mut Harness<'static, App>, speed: &str| {
        click(h, "speed");
        click(h, speed);
        let t0 = h.state().shared.session().time();
        h.state().shared.session().play();
        let frames = 30;
        for _ in 0..frames {
            h.step();
        }
        h.state().shared.session().pause();
        (
            h.state().shared.session().time() - t0,
            frames as f64 * f64::from(dt),
        )
    };
    let (real, wall) = advance(&mut h, "real time");
    assert!((real - wall).abs() <= 2.0 * period, "{real} s in {wall} s");
    let (slow, wall) = advance(&mut h, "10× slower");
    assert!(
        (slow - wall / 10.0).abs() <= 2.0 * period,
        "{slow} s in {wall} s"
    );
}

/// A/B compare runs both from the same start with the same hand input: with the same method on
/// both sides the scene is deterministic, so run B repeats run A exactly, also while the mouse
/// drags the hand and across a reset.
#[test]
fn a_and_b_share_the_start_and_the_hand_input() {
    use device_sim::wall1d::Wall1dMethod;
    let mut h = started();
    click(&mut h, "fig14");
    h.state()
        .shared
        .session()
        .set_methods([Wall1dMethod::Wtdr, Wall1dMethod::Wtdr], true)
        .expect("wtdr against wtdr");
    let same = |h: &Harness<'static, App>| {
        let s = h.state().shared.session();
        let runs = s.runs();
        assert_eq!(runs.len(), 2);
        format!("{:?}", runs[0].snapshot()) == format!("{:?}", runs[1].snapshot())
    };
    let start = handle(&h);
    let to = drag_in_top_view(&mut h, start, glam::DVec2::new(0.05, 0.13), |h, k| {
        h.state_mut().shared.session().advance(37);
        assert!(same(h), "B left A after drag step {k}");
    });
    press(&mut h, to, false);
    h.state_mut().shared.session().advance(300);
    assert!(same(&h));
    click(&mut h, buttons::RESET);
    h.state_mut().shared.session().advance(100);
    assert!(same(&h), "B left A after a reset");
}

/// A setup link applied to the app (as the web page applies its address's fragment): the
/// fields show the values the link names, in the fields' units (T in ms).
#[test]
fn a_setup_link_applied_to_the_app_shows_its_values_in_the_fields() {
    let mut h = started();
    let setup = link::from_fragment("v1&scene=wall1d&m=tdpa&b=20&k=5000&T=0.0005").unwrap();
    link::apply(&mut h.state_mut().shared, &setup).unwrap();
    h.run();
    let shown = |h: &Harness<'static, App>, label: &str| h.get_by_label(label).value();
    assert_eq!(shown(&h, "wave impedance b").as_deref(), Some("20"));
    assert_eq!(shown(&h, "wall stiffness k").as_deref(), Some("5000"));
    assert_eq!(shown(&h, "sample period T").as_deref(), Some("0.5"));
}

/// The desktop link box: a link typed in and loaded makes the session run the setup it names
/// (another scene here), and Copy link puts the link of the running setup on the clipboard.
#[test]
fn the_link_box_loads_a_typed_link_and_copies_the_running_setup() {
    let mut h = started();
    assert_eq!(h.state().shared.session().params().kind, SceneKind::Wall1d);
    let typed = "v1&scene=wall_follow&m=wtdr&b=20&k=5000";
    let want = link::from_fragment(typed).unwrap();
    type_into(&mut h, "setup link", typed);
    click(&mut h, link::LOAD);
    assert_eq!(Setup::of(&h.state().shared.session()), want);
    assert_eq!(
        h.state().shared.session().params().kind,
        SceneKind::WallFollow
    );
    h.get_by_label(link::COPY).click();
    h.step();
    let copied = h
        .output()
        .platform_output
        .commands
        .iter()
        .find_map(|c| match c {
            egui::OutputCommand::CopyText(t) => Some(t.clone()),
            _ => None,
        })
        .expect("Copy link copies text");
    assert_eq!(
        copied,
        link::to_fragment(&Setup::of(&h.state().shared.session()))
    );
    assert_eq!(link::from_fragment(&copied), Ok(want));
}

/// The fields `wtdr scene` has options for and the panel lacked: the 1-DOF wall's damping
/// (`--wall-damping`), and the two-link arm's mass scale (`--mass-scale`) and brake torque
/// (`--brake-torque`). A value typed in is what the scene runs; a value the scene refuses
/// (a mass or a torque that is not > 0, as the CLI refuses it) leaves the setup as it was and
/// says why.
#[test]
fn the_wall_damping_mass_scale_and_brake_torque_fields_set_the_scene_or_are_refused() {
    let mut h = started();
    type_into(&mut h, "wall damping B", "2.5");
    assert_eq!(controller(&h).wall_damping, 2.5);
    click(&mut h, "wall_follow");
    let defaults = device_sim::wall_follow::WallFollowParams::default();
    type_into(&mut h, "arm mass scale", "2");
    type_into(&mut h, "largest brake torque", "0.5");
    let run = {
        let s = h.state().shared.session();
        s.params().wall_follow_for(s.methods()[0])
    };
    assert_eq!(run.handle_mass, 2.0 * defaults.handle_mass);
    assert_eq!(run.link_mass, defaults.link_mass.map(|m| 2.0 * m));
    assert_eq!(run.rotor_inertia, 2.0 * defaults.rotor_inertia);
    assert_eq!(run.brake_max_torque, 0.5);
    for (label, bad) in [("arm mass scale", "0"), ("largest brake torque", "-1")] {
        let before = *h.state().shared.session().params();
        type_into(&mut h, label, bad);
        let m = h.state().shared.message.clone().expect("a message");
        assert!(
            m.error && m.text.contains("refused"),
            "{label} = {bad}: {m:?}"
        );
        assert_eq!(
            *h.state().shared.session().params(),
            before,
            "{label} = {bad}"
        );
    }
}

/// `wall_follow`'s default, filtered estimate leaves no passive b (docs/wall-follow-findings.md,
/// "Eq. (13) on what the two-link controller renders"): the warning comes with the reason and
/// names that file, which exists.
#[test]
fn the_no_passive_b_warning_of_wall_follow_says_why_and_where() {
    let mut h = started();
    click(&mut h, "wall_follow");
    assert!(h
        .query_by_label_contains("implemented, eq. (13): no b is passive")
        .is_some());
    assert!(h.query_by_label_contains(OUTSIDE_BAND).is_some());
    assert!(h.query_by_label_contains(NO_BAND_NOTE).is_some());
    assert!(h.query_by_label_contains(WALL_FOLLOW_FINDINGS).is_some());
    let doc = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(WALL_FOLLOW_FINDINGS);
    let text = std::fs::read_to_string(&doc).unwrap_or_else(|e| panic!("{}: {e}", doc.display()));
    assert!(text.contains("no b is passive"), "{}", doc.display());
}
