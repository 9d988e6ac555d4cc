//! A device on a pty for `wtdr` subcommands that talk to a board (`--port`).

/// A device (the firmware's request handler, `firmware_link::host::serve`) on one end of a pty
/// pair, for `wtdr link` to talk to through the other end's path.
pub struct PtyDevice {
    /// The path `wtdr` opens.
    pub path: String,
    stop: std::sync::Arc<std::sync::atomic::AtomicBool>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl PtyDevice {
    /// Starts a device whose watchdog period is `watchdog_ms` at first.
    pub fn start(watchdog_ms: u16) -> Self {
        use firmware_link::device::{board_name, Device};
        use firmware_link::wire::{DeviceInfo, PROTOCOL_VERSION};
        use wtdr_core::controller::{Config, Method, Params, MAX_DELAY_SAMPLES};
        let (mut dev, host) = serialport::TTYPort::pair().expect("pty pair");
        let path = serialport::SerialPort::name(&host).expect("pty path");
        let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
        let s = stop.clone();
        let thread = std::thread::spawn(move || {
            let _keep_open = host;
            let info = DeviceInfo {
                protocol: PROTOCOL_VERSION,
                firmware: [0, 0, 0],
                board: board_name("pty"),
                watchdog_ms,
                delay_capacity: MAX_DELAY_SAMPLES as u32,
            };
            let config = Config::new(Method::Wtdr, &Params::default()).unwrap();
            let mut device = Device::new(config, info);
            let _ = firmware_link::host::serve(&mut dev, &mut device, &s);
        });
        Self {
            path,
            stop,
            thread: Some(thread),
        }
    }
}

impl Drop for PtyDevice {
    fn drop(&mut self) {
        self.stop.store(true, std::sync::atomic::Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}
