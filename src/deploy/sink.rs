//! Command sinks for `drive --robot SINK`: `stdout` (JSON lines) and `udp:HOST:PORT` (one
//! datagram per message; the robot's odometry comes back on the same socket). `serial:` and
//! `ros2:` need the binary built with the matching cargo feature.

use super::wire::{Odometry, ToRobot, parse_odometry};
use crate::error::InputError;
use std::io::Write;
use std::net::{SocketAddr, ToSocketAddrs, UdpSocket};

/// Where commands go.
#[derive(Debug, Clone, PartialEq)]
pub enum SinkSpec {
    Stdout,
    Udp(String),
}

impl SinkSpec {
    /// Parse `--robot`.
    pub fn parse(s: &str) -> Result<Self, InputError> {
        let (kind, rest) = s.split_once(':').unwrap_or((s, ""));
        match (kind, rest) {
            ("stdout", "") => Ok(SinkSpec::Stdout),
            ("udp", a) if a.contains(':') => Ok(SinkSpec::Udp(a.to_string())),
            ("serial", _) | ("ros2", _) => Err(InputError(format!(
                "--robot {s}: this sacpid was built without the `{kind}` feature; rebuild with \
                 `cargo build --release --features {kind}`"
            ))),
            _ => Err(InputError(format!(
                "--robot {s}: expected stdout or udp:HOST:PORT"
            ))),
        }
    }
}

/// An open sink.
pub enum Sink {
    Stdout(std::io::Stdout),
    Udp { socket: UdpSocket, peer: SocketAddr },
}

impl Sink {
    /// Open a sink; an address that does not resolve is bad input naming it.
    pub fn open(spec: &SinkSpec) -> Result<Self, InputError> {
        match spec {
            SinkSpec::Stdout => Ok(Sink::Stdout(std::io::stdout())),
            SinkSpec::Udp(a) => {
                let bad = |e: String| InputError(format!("--robot udp:{a}: {e}"));
                let peer = a
                    .to_socket_addrs()
                    .map_err(|e| bad(e.to_string()))?
                    .next()
                    .ok_or_else(|| bad("no address".into()))?;
                let local: SocketAddr = if peer.is_ipv4() {
                    "0.0.0.0:0".parse().unwrap()
                } else {
                    "[::]:0".parse().unwrap()
                };
                let socket = UdpSocket::bind(local).map_err(|e| bad(e.to_string()))?;
                socket
                    .set_nonblocking(true)
                    .map_err(|e| bad(e.to_string()))?;
                Ok(Sink::Udp { socket, peer })
            }
        }
    }

    /// Send one message (a line on stdout, a datagram over UDP).
    pub fn send(&mut self, m: &ToRobot) -> std::io::Result<()> {
        let line = m.to_line();
        match self {
            Sink::Stdout(out) => {
                let mut o = out.lock();
                writeln!(o, "{line}")?;
                o.flush()
            }
            Sink::Udp { socket, peer } => {
                // A refused datagram (no robot listening yet) is reported by the kernel on a
                // later call; it does not stop the loop: the robot side has its own watchdog.
                match socket.send_to(line.as_bytes(), *peer) {
                    Err(e) if e.kind() == std::io::ErrorKind::ConnectionRefused => Ok(()),
                    r => r.map(|_| ()),
                }
            }
        }
    }

    /// The latest odometry received since the last call (UDP only); bad datagrams are counted.
    pub fn poll_odometry(&mut self, bad: &mut u64) -> Option<Odometry> {
        let Sink::Udp { socket, .. } = self else {
            return None;
        };
        let mut latest = None;
        let mut buf = [0u8; 2048];
        let mut errors = 0;
        loop {
            match socket.recv_from(&mut buf) {
                Ok((n, _)) => match std::str::from_utf8(&buf[..n]).ok().map(parse_odometry) {
                    Some(Ok(o)) => latest = Some(o),
                    _ => *bad += 1,
                },
                Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => return latest,
                // ECONNREFUSED from an earlier send is reported once: keep draining.
                Err(_) if errors < 16 => errors += 1,
                Err(_) => return latest,
            }
        }
    }

    /// Whether this sink is stdout (then reports go to stderr).
    pub fn is_stdout(&self) -> bool {
        matches!(self, Sink::Stdout(_))
    }
}
