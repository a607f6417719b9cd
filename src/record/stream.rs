//! Reading an MCAP file as a stream, with memory bounded by one chunk: mcap's sans-io
//! [`LinearReader`](mcap::sans_io::LinearReader) over the file, chunks decompressed one at a
//! time (none, zstd or lz4: every compression MCAP allows) and validated before their messages
//! are used, so a cut file yields the messages of its complete chunks only.

use crate::error::InputError;
use anyhow::Result;
use mcap::records::Record;
use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};
use std::collections::{BTreeMap, HashMap};
use std::io::{Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

/// What a channel carries.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelInfo {
    pub topic: String,
    /// `json`, `cdr`, ...
    pub message_encoding: String,
    /// `foxglove.CompressedImage`, `sensor_msgs/msg/CompressedImage`, ...
    pub schema_name: String,
    /// `jsonschema`, `ros2msg`, ...
    pub schema_encoding: String,
}

/// One record of interest.
#[derive(Debug, Clone)]
pub enum Raw {
    Metadata {
        name: String,
        metadata: BTreeMap<String, String>,
    },
    Message {
        channel: std::sync::Arc<ChannelInfo>,
        sequence: u32,
        /// ns
        log_time: u64,
        data: Vec<u8>,
    },
}

/// A file's messages in file order.
pub struct RawStream {
    path: PathBuf,
    file: std::io::BufReader<std::fs::File>,
    reader: LinearReader,
    schemas: HashMap<u16, (String, String)>,
    channels: HashMap<u16, std::sync::Arc<ChannelInfo>>,
    done: bool,
    /// Messages yielded so far.
    pub count: usize,
}

/// Why a stream ended early.
#[derive(Debug, Clone, PartialEq)]
pub enum Cut {
    /// The file ends inside a record or chunk (a killed run).
    Truncated(String),
}

fn bad(path: &Path, what: String) -> anyhow::Error {
    InputError(format!("{}: {what}", path.display())).into()
}

/// Whether the file ends with the MCAP magic (a complete file), read from its last bytes.
pub fn is_complete(path: &Path) -> Result<bool> {
    let mut f =
        std::fs::File::open(path).map_err(|e| bad(path, format!("cannot read recording: {e}")))?;
    let len = f.seek(SeekFrom::End(0))?;
    if len < 16 {
        return Ok(false);
    }
    f.seek(SeekFrom::End(-8))?;
    let mut tail = [0u8; 8];
    f.read_exact(&mut tail)?;
    Ok(tail == *mcap::MAGIC)
}

impl RawStream {
    /// Open `path`; it must start with the MCAP magic.
    pub fn open(path: &Path) -> Result<Self> {
        let mut f = std::fs::File::open(path)
            .map_err(|e| bad(path, format!("cannot read recording: {e}")))?;
        let mut head = [0u8; 8];
        if f.read_exact(&mut head).is_err() || head != *mcap::MAGIC {
            return Err(bad(
                path,
                "not an MCAP file (no MCAP magic at the start)".into(),
            ));
        }
        f.seek(SeekFrom::Start(0))?;
        let opts = LinearReaderOptions::default()
            .with_skip_end_magic(true)
            .with_prevalidate_chunk_crcs(true);
        Ok(Self {
            path: path.to_path_buf(),
            file: std::io::BufReader::with_capacity(1 << 16, f),
            reader: LinearReader::new_with_options(opts),
            schemas: HashMap::new(),
            channels: HashMap::new(),
            done: false,
            count: 0,
        })
    }

    /// The next metadata record or message; `Err(Cut)` when the file ends early; other
    /// errors (a corrupt record) are bad input naming the file.
    pub fn next_raw(&mut self) -> Result<Option<std::result::Result<Raw, Cut>>> {
        while !self.done {
            let ev = match self.reader.next_event() {
                None => {
                    self.done = true;
                    return Ok(None);
                }
                Some(Err(mcap::McapError::UnexpectedEof)) => {
                    self.done = true;
                    let why = format!(
                        "the file ends inside a record, after {} complete messages",
                        self.count
                    );
                    return Ok(Some(Err(Cut::Truncated(why))));
                }
                Some(Err(e)) => {
                    self.done = true;
                    if self.count == 0 {
                        return Err(bad(&self.path, format!("corrupt MCAP: {e}")));
                    }
                    let why = format!("corrupt data after {} complete messages: {e}", self.count);
                    return Ok(Some(Err(Cut::Truncated(why))));
                }
                Some(Ok(ev)) => ev,
            };
            match ev {
                LinearReadEvent::ReadRequest(n) => {
                    let buf = self.reader.insert(n);
                    let k = self.file.read(buf)?;
                    self.reader.notify_read(k);
                }
                LinearReadEvent::Record { data, opcode } => {
                    let rec = mcap::parse_record(opcode, data)
                        .map_err(|e| bad(&self.path, format!("corrupt MCAP record: {e}")))?;
                    if let Some(raw) = take(&mut self.schemas, &mut self.channels, rec) {
                        self.count += usize::from(matches!(raw, Raw::Message { .. }));
                        return Ok(Some(Ok(raw)));
                    }
                }
            }
        }
        Ok(None)
    }

    pub fn path(&self) -> &Path {
        &self.path
    }
}

/// Keep schemas and channels; turn metadata and messages into [`Raw`] records.
fn take(
    schemas: &mut HashMap<u16, (String, String)>,
    channels: &mut HashMap<u16, std::sync::Arc<ChannelInfo>>,
    rec: Record<'_>,
) -> Option<Raw> {
    match rec {
        Record::Schema { header, .. } => {
            schemas.insert(header.id, (header.name, header.encoding));
            None
        }
        Record::Channel(c) => {
            let (schema_name, schema_encoding) =
                schemas.get(&c.schema_id).cloned().unwrap_or_default();
            let info = ChannelInfo {
                topic: c.topic,
                message_encoding: c.message_encoding,
                schema_name,
                schema_encoding,
            };
            channels.insert(c.id, std::sync::Arc::new(info));
            None
        }
        Record::Metadata(m) => Some(Raw::Metadata {
            name: m.name,
            metadata: m.metadata,
        }),
        Record::Message { header, data } => {
            let channel = channels.get(&header.channel_id)?.clone();
            Some(Raw::Message {
                channel,
                sequence: header.sequence,
                log_time: header.log_time,
                data: data.into_owned(),
            })
        }
        _ => None,
    }
}

/// The channels of a complete file, from its summary section (no message is read): what
/// topic auto-detection chooses from. Empty when the file has no summary.
pub fn summary_channels(path: &Path) -> Result<Vec<ChannelInfo>> {
    let mut f = std::fs::File::open(path)?;
    let len = f.seek(SeekFrom::End(0))?;
    // Footer record: opcode, length (8), summary_start, summary_offset_start, crc; magic.
    let footer_len = 1 + 8 + 8 + 8 + 4;
    if len < (8 + footer_len + 8) as u64 || !is_complete(path)? {
        return Ok(Vec::new());
    }
    f.seek(SeekFrom::End(-(footer_len as i64) - 8))?;
    let mut footer = vec![0u8; footer_len];
    f.read_exact(&mut footer)?;
    let summary_start = u64::from_le_bytes(footer[9..17].try_into().unwrap());
    if summary_start == 0 || summary_start >= len {
        return Ok(Vec::new());
    }
    let summary_len = (len - 8 - footer_len as u64 - summary_start) as usize;
    f.seek(SeekFrom::Start(summary_start))?;
    let mut buf = vec![0u8; summary_len];
    f.read_exact(&mut buf)?;
    let (mut schemas, mut out) = (HashMap::new(), Vec::new());
    let mut i = 0;
    while i + 9 <= buf.len() {
        let op = buf[i];
        let n = u64::from_le_bytes(buf[i + 1..i + 9].try_into().unwrap()) as usize;
        let Some(body) = buf.get(i + 9..i + 9 + n) else {
            break;
        };
        match mcap::parse_record(op, body) {
            Ok(Record::Schema { header, .. }) => {
                schemas.insert(header.id, (header.name, header.encoding));
            }
            Ok(Record::Channel(c)) => {
                let (schema_name, schema_encoding) =
                    schemas.get(&c.schema_id).cloned().unwrap_or_default();
                out.push(ChannelInfo {
                    topic: c.topic,
                    message_encoding: c.message_encoding,
                    schema_name,
                    schema_encoding,
                });
            }
            _ => {}
        }
        i += 9 + n;
    }
    Ok(out)
}
