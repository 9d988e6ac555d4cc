//! Desktop app for the WTDR scenes (egui). The panels arrive with the GUI milestone;
//! until then `wtdr reproduce` writes the figures.
