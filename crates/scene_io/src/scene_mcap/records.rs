//! One pass over an MCAP file's records with the sans-IO linear reader, knowing nothing of
//! scenes: the schemas, the channels (as topics), the messages of the topics asked for and
//! one named metadata record.
//!
//! It never trusts the bytes: the linear reader is fed no more than they hold, checks the
//! chunk CRCs and caps any decompressed record at [`record_limit`]; the schema, channel,
//! message and metadata records are parsed here with bounds-checked lengths, so a length
//! field can never make it allocate more than the record holds.

use std::collections::{BTreeMap, HashMap};

use mcap::sans_io::linear_reader::{LinearReadEvent, LinearReader, LinearReaderOptions};

use super::record_limit;
use crate::error::{Error, Result};

/// One topic: its channel's schema and encodings, and the messages kept on it.
#[derive(Default)]
pub(super) struct Topic {
    pub(super) schema_name: String,
    pub(super) schema_encoding: String,
    pub(super) message_encoding: String,
    pub(super) messages: Vec<Vec<u8>>,
}

/// What the record pass collects.
#[derive(Default)]
pub(super) struct Records {
    schemas: HashMap<u16, (String, String)>,
    /// channel id -> topic
    channels: HashMap<u16, String>,
    /// Every topic with a channel; messages only on the topics asked for.
    pub(super) topics: BTreeMap<String, Topic>,
    /// The last metadata record with the name asked for.
    pub(super) metadata: Option<BTreeMap<String, String>>,
}

/// What the pass keeps beyond schemas and channels.
struct Wanted<'w> {
    /// Whether to keep the messages on a topic.
    messages: &'w dyn Fn(&str) -> bool,
    /// Name of the metadata record to keep.
    metadata: &'w str,
}

/// Reads every record of `bytes`, keeping the messages of the topics for which `keep`
/// holds and the (last) metadata record named `metadata_name`.
///
/// # Errors
/// [`Error::Mcap`] for a corrupt, truncated or malformed file.
pub(super) fn collect_records(
    bytes: &[u8],
    keep: &dyn Fn(&str) -> bool,
    metadata_name: &str,
) -> Result<Records> {
    let wanted = Wanted {
        messages: keep,
        metadata: metadata_name,
    };
    let options = LinearReaderOptions::default()
        .with_validate_chunk_crcs(true)
        .with_record_length_limit(record_limit(bytes.len()));
    let mut reader = LinearReader::new_with_options(options);
    let mut pos = 0usize;
    let mut c = Records::default();
    loop {
        let need = match reader.next_event() {
            None => break,
            Some(Err(e)) => {
                return Err(Error::Mcap {
                    message: format!("{e} (after reading {pos} of {} bytes)", bytes.len()),
                });
            }
            Some(Ok(LinearReadEvent::ReadRequest(n))) => n,
            Some(Ok(LinearReadEvent::Record { data, opcode })) => {
                handle_record(&mut c, &wanted, opcode, data)?;
                continue;
            }
        };
        let n = need.min(bytes.len() - pos);
        if n == 0 {
            return Err(Error::Mcap {
                message: format!(
                    "file ends after {} bytes in the middle of a record",
                    bytes.len()
                ),
            });
        }
        reader.insert(n).copy_from_slice(&bytes[pos..pos + n]);
        reader.notify_read(n);
        pos += n;
    }
    Ok(c)
}

/// Bounds-checked little-endian record parser (never allocates more than the record).
struct Rd<'a> {
    data: &'a [u8],
    opcode: u8,
}

impl<'a> Rd<'a> {
    fn bad(&self, what: &str) -> Error {
        Error::Mcap {
            message: format!(
                "record with opcode {:#04x} is malformed: {what}",
                self.opcode
            ),
        }
    }

    fn take(&mut self, n: usize) -> Result<&'a [u8]> {
        if n > self.data.len() {
            return Err(self.bad("a length runs past the end of the record"));
        }
        let (head, rest) = self.data.split_at(n);
        self.data = rest;
        Ok(head)
    }

    fn u16(&mut self) -> Result<u16> {
        let b = self.take(2)?;
        Ok(u16::from_le_bytes([b[0], b[1]]))
    }

    fn u32(&mut self) -> Result<u32> {
        let b = self.take(4)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }

    fn string(&mut self) -> Result<String> {
        let n = self.u32()? as usize;
        let b = self.take(n)?;
        std::str::from_utf8(b)
            .map(str::to_owned)
            .map_err(|_| self.bad("a string is not UTF-8"))
    }

    fn string_map(&mut self) -> Result<BTreeMap<String, String>> {
        let n = self.u32()? as usize;
        let body = self.take(n)?;
        let mut inner = Rd {
            data: body,
            opcode: self.opcode,
        };
        let mut map = BTreeMap::new();
        while !inner.data.is_empty() {
            let k = inner.string()?;
            let v = inner.string()?;
            if map.insert(k, v).is_some() {
                return Err(self.bad("duplicate key in a string map"));
            }
        }
        Ok(map)
    }
}

const OP_SCHEMA: u8 = 0x03;
const OP_CHANNEL: u8 = 0x04;
const OP_MESSAGE: u8 = 0x05;
const OP_METADATA: u8 = 0x0C;

fn handle_record(c: &mut Records, wanted: &Wanted<'_>, opcode: u8, data: &[u8]) -> Result<()> {
    let mut r = Rd { data, opcode };
    match opcode {
        OP_SCHEMA => {
            let id = r.u16()?;
            let name = r.string()?;
            let encoding = r.string()?;
            c.schemas.insert(id, (name, encoding));
        }
        OP_CHANNEL => {
            let id = r.u16()?;
            let schema_id = r.u16()?;
            let topic = r.string()?;
            let message_encoding = r.string()?;
            let _metadata = r.string_map()?;
            let (schema_name, schema_encoding) = if schema_id == 0 {
                (String::new(), String::new())
            } else {
                c.schemas
                    .get(&schema_id)
                    .cloned()
                    .ok_or_else(|| Error::Mcap {
                        message: format!(
                            "channel {id} (topic {topic}) refers to unknown schema {schema_id}"
                        ),
                    })?
            };
            c.channels.insert(id, topic.clone());
            let t = c.topics.entry(topic).or_default();
            t.schema_name = schema_name;
            t.schema_encoding = schema_encoding;
            t.message_encoding = message_encoding;
        }
        OP_MESSAGE => {
            let channel = r.u16()?;
            r.take(4 + 8 + 8)?; // sequence, log time, publish time
            let topic = c.channels.get(&channel).ok_or_else(|| Error::Mcap {
                message: format!("message on unknown channel {channel}"),
            })?;
            if (wanted.messages)(topic)
                && let Some(t) = c.topics.get_mut(topic)
            {
                t.messages.push(r.data.to_vec());
            }
        }
        OP_METADATA => {
            let name = r.string()?;
            let map = r.string_map()?;
            if name == wanted.metadata {
                c.metadata = Some(map);
            }
        }
        _ => {}
    }
    Ok(())
}
