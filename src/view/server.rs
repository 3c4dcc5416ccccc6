//! The socket side: a loopback listener whose connections each carry one request, parsed by
//! httparse and handed to [`App::handle`]. Headers are read up to [`MAX_HEAD`] bytes and a
//! body only when its declared length is within [`MAX_BODY`], so no request costs more
//! memory than that; a malformed or oversized request gets a 4xx JSON answer (or, for bytes
//! that are not HTTP, a 400) and the connection is closed. SIGINT and SIGTERM set a flag; a
//! watcher thread that sees it connects once to the listener, so the blocking accept wakes and
//! the loop ends: Ctrl-C stops the server cleanly, and no request waits for a polling tick.
//!
//! Not tiny_http: its 0.12 drains an unread body into a buffer of the *declared*
//! Content-Length, so one request declaring 1 TB aborted the process (tests/view.rs).

use super::api::{App, Request, Response, MAX_BODY};
use crate::error::{Error, Result};
use std::io::{Read, Write};
use std::net::{Ipv4Addr, SocketAddr, TcpListener, TcpStream};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::Duration;

/// The largest request line plus headers read.
pub const MAX_HEAD: usize = 16 * 1024;
/// Connections served at once; more are closed at once (a local page opens a few).
pub const MAX_CONNECTIONS: usize = 32;
/// The most unread bytes discarded after refusing a request.
const DRAIN_LIMIT: usize = 1 << 20;
/// How long a client may take to send its request or read the answer.
const IO_TIMEOUT: Duration = Duration::from_secs(10);
/// How often the watcher looks at the stop flag.
const STOP_TICK: Duration = Duration::from_millis(50);

/// A bound server, not yet serving.
pub struct Server {
    listener: TcpListener,
    addr: SocketAddr,
}

impl Server {
    /// Binds 127.0.0.1:`port` (0: a free port chosen by the system).
    pub fn bind(port: u16) -> Result<Self> {
        let what = format!("127.0.0.1:{port}");
        let listener =
            TcpListener::bind((Ipv4Addr::LOCALHOST, port)).map_err(|e| Error::io(&what, e))?;
        let addr = listener.local_addr().map_err(|e| Error::io(&what, e))?;
        Ok(Server { listener, addr })
    }

    /// The address it listens on.
    #[must_use]
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// The page's URL.
    #[must_use]
    pub fn url(&self) -> String {
        format!("http://{}/", self.addr)
    }

    /// Serves `app` until `stop` is set, one thread per connection (at most
    /// [`MAX_CONNECTIONS`]).
    pub fn serve(&self, app: &Arc<App>, stop: &AtomicBool) {
        let open = Arc::new(AtomicUsize::new(0));
        let done = AtomicBool::new(false);
        std::thread::scope(|scope| {
            // The watcher: accept blocks (an accept that polled would delay every request by up
            // to its tick), so a stop is delivered as one connection of our own.
            scope.spawn(|| {
                while !stop.load(Ordering::Relaxed) && !done.load(Ordering::Relaxed) {
                    std::thread::sleep(STOP_TICK);
                }
                let _ = TcpStream::connect_timeout(&self.addr, Duration::from_secs(1));
            });
            self.accept_until(app, stop, &open);
            done.store(true, Ordering::Relaxed);
        });
    }

    fn accept_until(&self, app: &Arc<App>, stop: &AtomicBool, open: &Arc<AtomicUsize>) {
        while !stop.load(Ordering::Relaxed) {
            match self.listener.accept() {
                Ok((stream, _)) if stop.load(Ordering::Relaxed) => drop(stream),
                Ok((stream, _)) => {
                    let _ = stream.set_nodelay(true);
                    if open.fetch_add(1, Ordering::AcqRel) >= MAX_CONNECTIONS {
                        open.fetch_sub(1, Ordering::AcqRel);
                        continue;
                    }
                    let app = app.clone();
                    let open = open.clone();
                    std::thread::spawn(move || {
                        serve_connection(&app, stream);
                        open.fetch_sub(1, Ordering::AcqRel);
                    });
                }
                // A connection reset before it was accepted ends that connection only (the
                // pause keeps a persistent error, such as too many open files, from spinning).
                Err(_) => std::thread::sleep(Duration::from_millis(5)),
            }
        }
    }
}

fn serve_connection(app: &App, mut stream: TcpStream) {
    let _ = stream.set_read_timeout(Some(IO_TIMEOUT));
    let _ = stream.set_write_timeout(Some(IO_TIMEOUT));
    let response = match read_request(&mut stream) {
        Ok(req) => app.handle(&req),
        // A connection that never sent a byte (a browser's spare connection, idle until the
        // timeout, or closed) is closed without an answer: a browser that sends its request
        // on it just then would take an answer written before the request for its own.
        Err(None) => {
            let _ = stream.shutdown(std::net::Shutdown::Both);
            return;
        }
        Err(Some(r)) => {
            let _ = write_response(&mut stream, &r);
            // Closing with unread bytes resets the connection, which can destroy the answer
            // before the client reads it: drain a bounded amount first.
            let _ = stream.set_read_timeout(Some(Duration::from_millis(200)));
            let mut sink = [0u8; 4096];
            let mut drained = 0;
            while drained < DRAIN_LIMIT {
                match stream.read(&mut sink) {
                    Ok(n) if n > 0 => drained += n,
                    _ => break,
                }
            }
            let _ = stream.shutdown(std::net::Shutdown::Both);
            return;
        }
    };
    let _ = write_response(&mut stream, &response);
    let _ = stream.shutdown(std::net::Shutdown::Both);
}

/// Reads one request: the head (up to [`MAX_HEAD`]), then a body of at most [`MAX_BODY`]
/// bytes; anything else is the error response to send, or `None` when not one byte arrived
/// (the connection closed, or stayed idle until the timeout).
fn read_request(stream: &mut TcpStream) -> std::result::Result<Request, Option<Response>> {
    match stream.peek(&mut [0u8; 1]) {
        Ok(n) if n > 0 => read_head_and_body(stream).map_err(Some),
        _ => Err(None),
    }
}

/// [`read_request`] once a first byte is there.
fn read_head_and_body(stream: &mut TcpStream) -> std::result::Result<Request, Response> {
    let mut buf = Vec::with_capacity(4096);
    let mut chunk = [0u8; 4096];
    loop {
        let n = stream
            .read(&mut chunk)
            .map_err(|e| Response::error(400, &format!("request: {e}")))?;
        if n == 0 {
            return Err(Response::error(
                400,
                "request: the connection closed before the headers ended",
            ));
        }
        buf.extend_from_slice(&chunk[..n]);
        let mut headers = [httparse::EMPTY_HEADER; 64];
        let mut parsed = httparse::Request::new(&mut headers);
        match parsed.parse(&buf) {
            Ok(httparse::Status::Complete(head_len)) => {
                let method = parsed.method.unwrap_or_default().to_string();
                let url = parsed.path.unwrap_or_default().to_string();
                let mut length = 0usize;
                for h in parsed.headers.iter() {
                    if h.name.eq_ignore_ascii_case("content-length") {
                        length = std::str::from_utf8(h.value)
                            .ok()
                            .and_then(|v| v.trim().parse().ok())
                            .ok_or_else(|| {
                                Response::error(
                                    400,
                                    "Content-Length: expected a whole number of bytes",
                                )
                            })?;
                    } else if h.name.eq_ignore_ascii_case("transfer-encoding") {
                        return Err(Response::error(
                            411,
                            "Transfer-Encoding: not accepted; send a Content-Length",
                        ));
                    }
                }
                if length > MAX_BODY {
                    return Err(Response::error(
                        413,
                        &format!("request body: {length} bytes is over the limit of {MAX_BODY}"),
                    ));
                }
                let mut body = buf[head_len..].to_vec();
                body.truncate(length);
                while body.len() < length {
                    let want = (length - body.len()).min(chunk.len());
                    let n = stream
                        .read(&mut chunk[..want])
                        .map_err(|e| Response::error(400, &format!("request body: {e}")))?;
                    if n == 0 {
                        return Err(Response::error(
                            400,
                            &format!(
                                "request body: {} of the {length} bytes declared arrived",
                                body.len()
                            ),
                        ));
                    }
                    body.extend_from_slice(&chunk[..n]);
                }
                return Ok(Request { method, url, body });
            }
            Ok(httparse::Status::Partial) if buf.len() <= MAX_HEAD => {}
            Ok(httparse::Status::Partial) => {
                return Err(Response::error(
                    431,
                    &format!("request head: over the limit of {MAX_HEAD} bytes"),
                ));
            }
            Err(e) => {
                return Err(Response::error(
                    400,
                    &format!("request: not HTTP/1.x ({e})"),
                ))
            }
        }
    }
}

fn reason(status: u16) -> &'static str {
    match status {
        200 => "OK",
        400 => "Bad Request",
        403 => "Forbidden",
        404 => "Not Found",
        405 => "Method Not Allowed",
        409 => "Conflict",
        411 => "Length Required",
        413 => "Payload Too Large",
        422 => "Unprocessable Content",
        431 => "Request Header Fields Too Large",
        _ => "Internal Server Error",
    }
}

fn write_response(stream: &mut TcpStream, r: &Response) -> std::io::Result<()> {
    let head = format!(
        "HTTP/1.1 {} {}\r\nContent-Type: {}\r\nContent-Length: {}\r\nCache-Control: no-store\r\nX-Content-Type-Options: nosniff\r\nConnection: close\r\n\r\n",
        r.status,
        reason(r.status),
        r.content_type,
        r.body.len()
    );
    stream.write_all(head.as_bytes())?;
    stream.write_all(&r.body)?;
    stream.flush()
}
