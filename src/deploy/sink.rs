//! Command sinks for `drive --robot SINK`: `stdout` (JSON lines), `udp:HOST:PORT` (one
//! datagram per message; the robot's odometry comes back on the same socket) and, built with
//! `--features serial`, `serial:DEV@BAUD` (lines both ways). `ros2:` is not built in: bridge
//! with `examples/ros2_bridge.py`.

use super::wire::{Odometry, ToRobot, parse_odometry};
use crate::error::InputError;
use std::io::Write;
use std::net::{SocketAddr, ToSocketAddrs, UdpSocket};

/// Where commands go.
#[derive(Debug, Clone, PartialEq)]
pub enum SinkSpec {
    Stdout,
    Udp(String),
    /// Device and baud rate.
    Serial(String, u32),
    /// A ROS 2 velocity topic, `,stamped` for TwistStamped.
    Ros2(String),
}

impl SinkSpec {
    /// Parse `--robot`.
    pub fn parse(s: &str) -> Result<Self, InputError> {
        let (kind, rest) = s.split_once(':').unwrap_or((s, ""));
        match (kind, rest) {
            ("stdout", "") => Ok(SinkSpec::Stdout),
            ("udp", a) if a.contains(':') => Ok(SinkSpec::Udp(a.to_string())),
            ("serial", d) if cfg!(feature = "serial") => {
                let (dev, baud) = d.split_once('@').unwrap_or((d, "115200"));
                let baud = baud.parse().map_err(|_| {
                    InputError(format!(
                        "--robot {s}: expected serial:DEV@BAUD, e.g. serial:/dev/ttyACM0@115200"
                    ))
                })?;
                Ok(SinkSpec::Serial(dev.to_string(), baud))
            }
            ("serial", _) => Err(InputError(format!(
                "--robot {s}: this sacpid was built without the `serial` feature; rebuild with \
                 `cargo build --release --features serial`"
            ))),
            ("ros2", t) if cfg!(feature = "ros2") && t.starts_with('/') => {
                Ok(SinkSpec::Ros2(t.into()))
            }
            ("ros2", _) => Err(InputError(format!(
                "--robot {s}: expected ros2:/cmd_vel[,stamped] in a sacpid built with `--features ros2`; \
                 without it, bridge: `python3 examples/ros2_bridge.py -- sacpid drive ... --robot stdout`"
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
    Udp {
        socket: UdpSocket,
        peer: SocketAddr,
    },
    #[cfg(feature = "ros2")]
    Ros2(Box<super::ros2::Ros2Sink>),
    #[cfg(feature = "serial")]
    Serial {
        port: Box<dyn serialport::SerialPort>,
        line: Vec<u8>,
    },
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
            #[cfg(feature = "serial")]
            SinkSpec::Serial(dev, baud) => {
                let port = serialport::new(dev, *baud)
                    .timeout(std::time::Duration::from_millis(1))
                    .open()
                    .map_err(|e| InputError(format!("--robot serial:{dev}@{baud}: {e}")))?;
                Ok(Sink::Serial {
                    port,
                    line: Vec::new(),
                })
            }
            #[cfg(not(feature = "serial"))]
            SinkSpec::Serial(dev, _) => Err(InputError(format!(
                "--robot serial:{dev}: built without the `serial` feature"
            ))),
            #[cfg(feature = "ros2")]
            SinkSpec::Ros2(t) => Ok(Sink::Ros2(Box::new(super::ros2::Ros2Sink::open(t)?))),
            #[cfg(not(feature = "ros2"))]
            SinkSpec::Ros2(t) => Err(InputError(format!(
                "--robot ros2:{t}: built without `ros2`"
            ))),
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
            #[cfg(feature = "ros2")]
            Sink::Ros2(r) => {
                let (v, w) = m.velocity();
                r.send(v, w)
            }
            #[cfg(feature = "serial")]
            Sink::Serial { port, .. } => {
                port.write_all(line.as_bytes())?;
                port.write_all(b"\n")?;
                port.flush()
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
        #[cfg(feature = "ros2")]
        if let Sink::Ros2(r) = self {
            return r.poll_odometry();
        }
        #[cfg(feature = "serial")]
        if let Sink::Serial { port, line } = self {
            return poll_serial(port.as_mut(), line, bad);
        }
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

/// Complete odometry lines read from a serial port so far (the latest wins).
#[cfg(feature = "serial")]
fn poll_serial(
    port: &mut dyn serialport::SerialPort,
    line: &mut Vec<u8>,
    bad: &mut u64,
) -> Option<Odometry> {
    let mut latest = None;
    let mut buf = [0u8; 1024];
    while let Ok(n) = port.read(&mut buf) {
        if n == 0 {
            break;
        }
        for &b in &buf[..n] {
            if b == b'\n' {
                match std::str::from_utf8(line).ok().map(parse_odometry) {
                    Some(Ok(o)) => latest = Some(o),
                    _ if line.iter().all(u8::is_ascii_whitespace) => {}
                    _ => *bad += 1,
                }
                line.clear();
            } else if line.len() < 4096 {
                line.push(b);
            }
        }
    }
    latest
}
