//! The page side: start the app on a canvas, keep the URL fragment and the setup in step,
//! read the viewer's flags from the query (`?play`, `?speed=fastest`), and leave the frame
//! count and the simulated time on the canvas for tests.

use wasm_bindgen::prelude::*;
use wtdr_gui::link::{self, Setup};
use wtdr_gui::session::Speed;
use wtdr_gui::{App, Shared};

/// The app with the page around it.
struct WebApp {
    app: App,
    canvas: web_sys::HtmlCanvasElement,
    frames: u64,
    /// The fragment last read from or written to the address bar (without `#`).
    fragment: String,
}

fn window() -> Option<web_sys::Window> {
    web_sys::window()
}

fn location_fragment() -> String {
    window()
        .and_then(|w| w.location().hash().ok())
        .map(|h| h.trim_start_matches('#').to_owned())
        .unwrap_or_default()
}

fn write_fragment(fragment: &str) {
    // replaceState: a changed parameter is not a page to go back to.
    if let Some(h) = window().and_then(|w| w.history().ok()) {
        let _ = h.replace_state_with_url(&JsValue::NULL, "", Some(&format!("#{fragment}")));
    }
}

impl WebApp {
    fn new(canvas: web_sys::HtmlCanvasElement) -> Self {
        let mut app = App::new(Shared::inline());
        let fragment = location_fragment();
        if !fragment.is_empty() {
            load(&mut app.shared, &fragment);
        }
        // The query is for the viewer, not the setup: `?play` starts playing,
        // `?speed=fastest` runs as fast as the frame's work budget allows.
        let query = window()
            .and_then(|w| w.location().search().ok())
            .unwrap_or_default();
        let flags: Vec<&str> = query.trim_start_matches('?').split('&').collect();
        {
            let mut s = app.shared.session();
            if flags.contains(&"speed=fastest") {
                s.set_speed(Speed::Fastest);
            }
            if flags.contains(&"play") {
                s.play();
            }
        }
        Self {
            app,
            canvas,
            frames: 0,
            fragment,
        }
    }

    /// Follows the address bar when the user edits the fragment, and writes the running setup
    /// into it when the setup changes.
    fn sync_fragment(&mut self) {
        let typed = location_fragment();
        if typed != self.fragment && !typed.is_empty() {
            load(&mut self.app.shared, &typed);
        }
        let current = link::to_fragment(&Setup::of(&self.app.shared.session()));
        if current != typed {
            write_fragment(&current);
        }
        self.fragment = current;
    }

    fn publish(&self) {
        let s = self.app.shared.session();
        let set = |k: &str, v: &str| {
            let _ = self.canvas.set_attribute(k, v);
        };
        set("data-wtdr-frame", &self.frames.to_string());
        set("data-wtdr-time", &format!("{}", s.time()));
        set("data-wtdr-samples", &s.samples().to_string());
        set("data-wtdr-playing", if s.playing() { "1" } else { "0" });
        set("data-wtdr-setup", &self.fragment);
        drop(s);
        let message = self.app.shared.message.as_ref().map(|m| m.text.as_str());
        set("data-wtdr-message", message.unwrap_or(""));
    }
}

fn load(shared: &mut Shared, fragment: &str) {
    match link::from_fragment(fragment) {
        Ok(setup) => {
            let _ = link::apply(shared, &setup);
        }
        Err(e) => shared.refuse(format!("link in the address refused: {e}")),
    }
}

impl eframe::App for WebApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.app.show(ui);
        self.frames += 1;
        self.sync_fragment();
        self.publish();
    }
}

/// Starts the app on the canvas with id `canvas_id`.
///
/// # Errors
/// No such canvas, or no WebGL2 to draw with.
#[wasm_bindgen]
pub async fn start(canvas_id: String) -> Result<(), JsValue> {
    let canvas = window()
        .and_then(|w| w.document())
        .and_then(|d| d.get_element_by_id(&canvas_id))
        .ok_or_else(|| JsValue::from_str(&format!("no element #{canvas_id}")))?
        .dyn_into::<web_sys::HtmlCanvasElement>()
        .map_err(|_| JsValue::from_str(&format!("#{canvas_id} is not a canvas")))?;
    let app = WebApp::new(canvas.clone());
    eframe::WebRunner::new()
        .start(
            canvas,
            eframe::WebOptions::default(),
            Box::new(move |_cc| Ok(Box::new(app))),
        )
        .await
}
