//! A viewer that goes away mid-stream: `ctsim run --connect` to a local gRPC server
//! that is shut down while the run streams to it. Expected: a warning that names the simulated
//! time at which the viewer went away, the run stopped there (the documented choice: what it
//! would compute after that could not reach the viewer), exit code 1, and the final messages
//! saying that the stream is incomplete; the run must not hang on the dead connection.
//!
//! The server is a minimal in-process HTTP/2 (gRPC) endpoint on 127.0.0.1 built on the `h2`
//! crate (already in the dependency tree through Rerun's gRPC client): it accepts the client's
//! connection and its `WriteMessages` stream and counts the bytes it receives, as a viewer's
//! server takes them, without decoding them. Shutting it down closes its sockets, as a viewer
//! process that exits does.

use std::net::SocketAddr;
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// A local gRPC endpoint that takes every stream it is sent.
struct Server {
    addr: SocketAddr,
    received: Arc<AtomicU64>,
    stop: Option<tokio::sync::oneshot::Sender<()>>,
    thread: Option<JoinHandle<()>>,
}

impl Server {
    fn start() -> Self {
        let received = Arc::new(AtomicU64::new(0));
        let (addr_tx, addr_rx) = std::sync::mpsc::channel();
        let (stop, stopped) = tokio::sync::oneshot::channel::<()>();
        let counter = received.clone();
        let thread = std::thread::spawn(move || {
            let runtime = tokio::runtime::Builder::new_current_thread()
                .enable_all()
                .build()
                .expect("tokio runtime");
            runtime.block_on(async move {
                let listener = tokio::net::TcpListener::bind("127.0.0.1:0")
                    .await
                    .expect("bind 127.0.0.1");
                addr_tx
                    .send(listener.local_addr().expect("local address"))
                    .expect("test waits for the address");
                let accept = async {
                    while let Ok((socket, _)) = listener.accept().await {
                        tokio::spawn(serve(socket, counter.clone()));
                    }
                };
                tokio::select! {
                    () = accept => {}
                    _ = stopped => {}
                }
            });
            // Dropping the runtime drops every connection: the sockets close.
            drop(runtime);
        });
        let addr = addr_rx
            .recv_timeout(Duration::from_secs(10))
            .expect("the server binds");
        Self {
            addr,
            received,
            stop: Some(stop),
            thread: Some(thread),
        }
    }

    fn url(&self) -> String {
        format!("rerun+http://{}/proxy", self.addr)
    }

    fn received(&self) -> u64 {
        self.received.load(Ordering::Relaxed)
    }

    /// Shuts the server down and waits until its sockets are closed.
    fn shut_down(&mut self) {
        if let Some(stop) = self.stop.take() {
            stop.send(()).ok();
        }
        if let Some(thread) = self.thread.take() {
            thread.join().expect("server thread");
        }
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        self.shut_down();
    }
}

/// One HTTP/2 connection: accepts its streams and drains their bodies, counting the bytes.
async fn serve(socket: tokio::net::TcpStream, received: Arc<AtomicU64>) {
    let Ok(mut connection) = h2::server::handshake(socket).await else {
        return;
    };
    while let Some(Ok((request, respond))) = connection.accept().await {
        let received = received.clone();
        tokio::spawn(async move {
            // Held open while the client streams: a viewer answers only when the stream ends.
            let _respond = respond;
            let mut body = request.into_body();
            while let Some(Ok(data)) = body.data().await {
                received.fetch_add(data.len() as u64, Ordering::Relaxed);
                body.flow_control().release_capacity(data.len()).ok();
            }
        });
    }
}

/// Bytes the server takes before it is shut down: well after the static content and the
/// first snapshots, well before the end of the run (the whole stream is several MB).
const SHUT_DOWN_AFTER_BYTES: u64 = 400_000;

#[test]
fn viewer_that_goes_away_mid_run_is_reported_and_stops_the_run() {
    let mut server = Server::start();
    let json = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("ctsim-viewer-gone.json");
    std::fs::remove_file(&json).ok();
    let mut child = Command::new(env!("CARGO_BIN_EXE_ctsim"))
        // The paper's case at 60 m/s: 5.02 s simulated, long enough after the shut-down for
        // the recorder to find the connection closed before the run's end on a quiet machine
        // (the default's 3.01 s ended first there once: a batch in flight hid the closing).
        .args(["run", "paper_type1_v60_primary_only", "--no-progress"])
        .arg(format!("--connect={}", server.url()))
        .arg("--summary-json")
        .arg(&json)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("ctsim starts");

    let deadline = Instant::now() + Duration::from_secs(120);
    while server.received() < SHUT_DOWN_AFTER_BYTES {
        assert!(
            child.try_wait().expect("child status").is_none(),
            "ctsim ended before the server had {SHUT_DOWN_AFTER_BYTES} bytes (got {})",
            server.received()
        );
        assert!(Instant::now() < deadline, "no data reached the server");
        std::thread::sleep(Duration::from_millis(5));
    }
    server.shut_down();
    let received = server.received();

    // The run must end by itself, not hang on the dead connection.
    let deadline = Instant::now() + Duration::from_secs(60);
    while child.try_wait().expect("child status").is_none() {
        if Instant::now() > deadline {
            child.kill().ok();
            panic!("ctsim did not end within 60 s of the viewer going away");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let out = child.wait_with_output().expect("ctsim output");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        out.status.code(),
        Some(1),
        "exit code\nstdout:\n{stdout}\nstderr:\n{stderr}"
    );

    // The warning names the simulated time; it lies inside the run (5.0209 s in all).
    let warning = stderr
        .lines()
        .find(|l| l.starts_with("warning: the viewer went away at t = "))
        .unwrap_or_else(|| panic!("no warning in\n{stderr}"));
    let t: f64 = warning["warning: the viewer went away at t = ".len()..]
        .split(' ')
        .next()
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no time in {warning}"));
    assert!(t > 0.0 && t < 5.0, "t = {t} is not mid-run: {warning}");
    assert!(warning.contains("the stream is incomplete"), "{warning}");
    assert_eq!(
        stderr.lines().last(),
        Some(warning),
        "the warning is the last message"
    );
    assert!(
        stdout.contains("recording    INCOMPLETE: the viewer went away at t = "),
        "{stdout}"
    );
    assert!(
        !stdout.contains("streamed to the viewer"),
        "no claim of a complete stream: {stdout}"
    );
    // The results of the part that ran. The recorder stops taking frames when it finds the
    // connection closed, so the run stops there, unless the simulation (which may run ahead
    // of the recorder by the channel's capacity) had already finished; the warning says which.
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).expect("summary JSON written"))
            .expect("summary JSON parses");
    let simulated = summary["simulated_time_s"]
        .as_f64()
        .expect("simulated time");
    match summary["stop_reason"].as_str() {
        Some("recorder_gone") => {
            assert!(simulated >= t && simulated < 5.0209, "{simulated} {t}");
            assert!(warning.contains("the run was stopped at t = "), "{warning}");
        }
        Some("completed") => assert!(warning.contains("the run itself completed"), "{warning}"),
        other => panic!("stop reason {other:?}"),
    }
    assert!(received >= SHUT_DOWN_AFTER_BYTES);
}
