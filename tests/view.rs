//! `brdfkit view` over a real socket: the URL on the first line, loopback only, malformed
//! and oversized requests answered without stopping the server, Ctrl-C (SIGINT) ending it
//! with exit 0, and bad command lines refused before anything is bound.

mod common;

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::process::{Child, Command, Stdio};
use std::time::Duration;

struct Viewer {
    child: Child,
    addr: SocketAddr,
}

impl Viewer {
    fn start(args: &[&str], dir: &std::path::Path) -> Viewer {
        let mut child = Command::new(env!("CARGO_BIN_EXE_brdfkit"))
            .arg("view")
            .args(args)
            .current_dir(dir)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("brdfkit view starts");
        let mut line = String::new();
        BufReader::new(child.stdout.take().unwrap())
            .read_line(&mut line)
            .unwrap();
        let url = line.trim();
        let host = url
            .strip_prefix("http://")
            .and_then(|r| r.strip_suffix('/'))
            .unwrap_or_else(|| panic!("first line is not the URL: {line:?}"));
        let addr: SocketAddr = host.parse().unwrap();
        assert!(addr.ip().is_loopback(), "{addr}");
        Viewer { child, addr }
    }

    /// Sends raw bytes and returns what came back (status line first), or "" if the server
    /// closed the connection without an answer.
    fn raw(&self, bytes: &[u8]) -> String {
        let mut s = TcpStream::connect(self.addr).unwrap();
        s.set_read_timeout(Some(Duration::from_secs(20))).unwrap();
        // The server may close before reading everything; that is an answer too.
        let _ = s.write_all(bytes);
        let _ = s.shutdown(std::net::Shutdown::Write);
        let mut out = Vec::new();
        let _ = s.read_to_end(&mut out);
        String::from_utf8_lossy(&out).into_owned()
    }

    fn post(&self, path: &str, body: &str) -> String {
        self.raw(
            format!(
                "POST {path} HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{body}",
                body.len()
            )
            .as_bytes(),
        )
    }

    fn get(&self, path: &str) -> String {
        self.raw(format!("GET {path} HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n").as_bytes())
    }

    /// SIGINT, then the exit status and stderr.
    fn interrupt(mut self) -> (Option<i32>, String) {
        let pid = self.child.id().to_string();
        assert!(Command::new("kill")
            .args(["-INT", &pid])
            .status()
            .unwrap()
            .success());
        let status = self.child.wait().unwrap();
        let mut err = String::new();
        self.child
            .stderr
            .take()
            .unwrap()
            .read_to_string(&mut err)
            .unwrap();
        (status.code(), err)
    }
}

fn status_of(response: &str) -> u16 {
    response
        .split_whitespace()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(0)
}

#[test]
fn serves_the_page_survives_bad_requests_and_stops_on_ctrl_c() {
    let dir = common::temp_dir();
    let v = Viewer::start(&["ggx alpha=0.3"], dir.path());
    let page = v.get("/");
    assert_eq!(status_of(&page), 200, "{page}");
    assert!(page.contains("<canvas id=\"polar\""));
    let initial = v.get("/api/initial");
    assert!(initial.contains("\"alpha_x\":0.3"), "{initial}");

    // Garbage, a truncated request line, a body over the limit (declared and sent), a
    // declared length with no body, a huge header, an unknown method: each gets an answer
    // or a closed connection, never a dead server.
    // A connection that sends nothing is closed without an answer (a browser's spare
    // connection must not be handed a response before its request).
    assert_eq!(
        v.raw(b""),
        "",
        "an answer to a connection that sent nothing"
    );
    // The WebGL views' routes over the socket, and a bad request to each.
    let shader = v.post(
        "/api/shader",
        r#"{"brdf": {"model": "ggx", "variant": "default"}}"#,
    );
    assert_eq!(status_of(&shader), 200, "{shader}");
    assert!(shader.contains("uniform float alpha_x;"), "{shader}");
    let bad = v.post(
        "/api/shader",
        r#"{"brdf": {"model": "ggx", "params": {"alpha_x": 9}}}"#,
    );
    assert_eq!(status_of(&bad), 400, "{bad}");
    assert_eq!(status_of(&v.get("/api/dfg?model=ggx&size=8")), 200);
    assert_eq!(status_of(&v.get("/api/dfg?size=9999")), 400);
    let big = "x".repeat(200_000);
    let cases: Vec<(Vec<u8>, Option<u16>)> = vec![
        (b"\x00\x01\x02 garbage\r\n\r\n".to_vec(), Some(400)),
        (b"GET".to_vec(), Some(400)),
        (
            format!(
                "POST /api/polar HTTP/1.1\r\nHost: x\r\nContent-Length: {}\r\n\r\n{big}",
                big.len()
            )
            .into_bytes(),
            Some(413),
        ),
        (
            b"POST /api/polar HTTP/1.1\r\nHost: x\r\nContent-Length: 999999999999\r\n\r\n".to_vec(),
            Some(413),
        ),
        (
            format!("GET / HTTP/1.1\r\nHost: x\r\nX-Big: {big}\r\n\r\n").into_bytes(),
            Some(431),
        ),
        (
            b"POST /api/polar HTTP/1.1\r\nHost: x\r\nContent-Length: 50\r\n\r\n{\"brdf\"".to_vec(),
            Some(400),
        ),
        (
            b"POST /api/polar HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n\r\n0\r\n\r\n"
                .to_vec(),
            Some(411),
        ),
        (
            b"BREW /api/polar HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n".to_vec(),
            Some(405),
        ),
    ];
    for (bytes, want) in cases {
        let r = v.raw(&bytes);
        if let Some(code) = want {
            assert_eq!(status_of(&r), code, "{}", &r[..r.len().min(300)]);
            assert!(r.contains("{\"error\":"), "{r}");
        }
        let alive = v.get("/api/models");
        assert_eq!(
            status_of(&alive),
            200,
            "after {:?}",
            String::from_utf8_lossy(&bytes[..bytes.len().min(60)])
        );
    }
    let r = v.post(
        "/api/polar",
        "{\"brdf\": {\"model\": \"ggx\", \"params\": {\"alpha\": 7}}}",
    );
    assert_eq!(status_of(&r), 400, "{r}");
    let r = v.post("/api/load", "{\"path\": \"../../etc/passwd\"}");
    assert_eq!(status_of(&r), 403, "{r}");
    let r = v.post(
        "/api/polar",
        "{\"brdf\": {\"model\": \"ggx\"}, \"theta_i\": 30}",
    );
    assert_eq!(status_of(&r), 200, "{r}");

    let (code, err) = v.interrupt();
    assert_eq!(code, Some(0), "{err}");
    assert!(err.contains("stopped"), "{err}");
    // It wrote nothing into the folder it served.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

#[test]
fn the_port_flag_binds_that_port_on_loopback() {
    let dir = common::temp_dir();
    // A port that is free now: bind 0, read it, release it.
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let v = Viewer::start(&["--port", &port.to_string()], dir.path());
    assert_eq!(v.addr.port(), port);
    // Taken: the second server fails with an I/O error (exit 3), naming the address.
    let r = common::brdfkit(&["view", "--port", &port.to_string()]);
    assert_eq!(r.code, 3, "{}", r.stderr);
    assert!(
        r.stderr.contains(&format!("127.0.0.1:{port}")),
        "{}",
        r.stderr
    );
    v.interrupt();
}

#[test]
fn bad_items_are_refused_before_serving() {
    common::expect_usage_error(&["view", "nosuchmodel"], &["nosuchmodel"]);
    common::expect_usage_error(&["view", "ggx alpha=5"], &["alpha"]);
}
