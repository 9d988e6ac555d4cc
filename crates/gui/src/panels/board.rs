//! The board panel: processor-in-the-loop from the app is not built yet; the panel says which
//! CLI commands do it today.

use egui::Ui;

use crate::shared::Shared;

/// The board panel.
#[derive(Default)]
pub struct BoardPanel {}

impl BoardPanel {
    /// Draws the panel.
    pub fn ui(&mut self, ui: &mut Ui, _shared: &mut Shared) {
        ui.heading("Board (processor-in-the-loop)");
        ui.label(
            "Running the scene against the firmware is not in the app yet. From a terminal:\n\
             • wtdr pil --port /dev/ttyACM0   (a board running the firmware)\n\
             • wtdr pil --qemu   (the firmware on QEMU)\n\
             • wtdr link --port …   (link health: round trip, lost, corrupt, out-of-order frames)",
        );
    }
}
