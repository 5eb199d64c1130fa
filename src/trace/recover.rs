/*! Rewriting a cut trace (a writer killed with SIGKILL, a file truncated at any byte) into a
complete, indexed MCAP file: [`recover`].

The input's records are walked in file order. Schemas, channels and messages are kept from
every complete chunk (its CRC checked) and from the readable prefix of a chunk cut short: the
zstd stream is decoded as far as it goes and every whole record in it is kept. Reading stops at
the first record that does not fit in the file; a chunk whose checksum does not match is
dropped whole and reading goes on after it. The output is written with the writer's options
(zstd chunks, summary, indexes and footer).
*/

use super::writer;
use crate::error::{Error, ErrorKind, Result, short};
use mcap::records::{MessageHeader, op};
use std::collections::BTreeMap;
use std::io::Read as _;
use std::path::Path;

/// What [`recover`] kept and dropped.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Recovered {
    /// Messages written to the output.
    pub kept: usize,
    /// Of those, the messages read from the prefix of a chunk cut short.
    pub from_cut_chunk: usize,
    /// Whole message records found but not written: in a chunk whose checksum does not match,
    /// or on a channel with no channel record.
    pub dropped: usize,
    /// Bytes of the input after the last record read whole (0 for a complete file).
    pub dropped_bytes: u64,
    /// Whether the input ended with its data-end record (a complete file).
    pub complete: bool,
}

impl std::fmt::Display for Recovered {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "kept {} messages ({} from a chunk cut short), dropped {} whole messages and the last {} bytes ({})",
            self.kept,
            self.from_cut_chunk,
            self.dropped,
            self.dropped_bytes,
            if self.complete { "the input was complete" } else { "the input was cut short" }
        )
    }
}

/// Schemas, channels and messages read from the input, in file order.
#[derive(Default)]
struct Salvage {
    library: String,
    profile: String,
    schemas: BTreeMap<u16, (String, String, Vec<u8>)>,
    channels: BTreeMap<u16, mcap::records::Channel>,
    messages: Vec<(MessageHeader, Vec<u8>)>,
    /// Bytes that chunks may still decompress to: the memory limit
    /// ([`crate::config::memory_limit`]), so that a crafted file cannot exhaust memory.
    budget: u64,
    report: Recovered,
}

/// One record framed in `buf` at `at`: its opcode, its body and the offset after it; `None`
/// when the record does not fit in `buf`.
pub(super) fn frame(buf: &[u8], at: usize) -> Option<(u8, &[u8], usize)> {
    let head = buf.get(at..at.checked_add(9)?)?;
    let len = usize::try_from(u64::from_le_bytes(head[1..9].try_into().ok()?)).ok()?;
    let end = (at + 9).checked_add(len)?;
    Some((head[0], buf.get(at + 9..end)?, end))
}

/// How far an MCAP file (whole or cut) reads safely: the offset of its first damaged
/// top-level record (the file's length when there is none), and what is wrong there.
pub(super) struct Scan {
    /// Bytes before the first damaged record.
    pub end: usize,
    /// The damage, naming the record's offset.
    pub damage: Option<String>,
}

/// Checks the top-level records of `buf` up to the data end: each must fit in the file, and
/// each chunk must decompress to the size its header claims (at most `limit` bytes), match
/// its CRC and hold whole records. The MCAP reader allocates what those lengths claim before
/// it reads, so what follows the first damage must not reach it.
pub(super) fn scan(buf: &[u8], limit: u64) -> Scan {
    let mut at = mcap::MAGIC.len();
    loop {
        let damage = match frame(buf, at) {
            None if at >= buf.len() => return Scan { end: at, damage: None },
            None => "it runs past the end of the file".to_string(),
            Some((op::DATA_END | op::FOOTER, _, _)) => return Scan { end: buf.len(), damage: None },
            Some((op::CHUNK, body, next)) => match check_chunk(body, limit) {
                Ok(()) => {
                    at = next;
                    continue;
                }
                Err(why) => why,
            },
            Some((_, _, next)) => {
                at = next;
                continue;
            }
        };
        return Scan { end: at, damage: Some(format!("the record at byte {at}: {damage}")) };
    }
}

/// Checks one whole chunk record's body (see [`scan`]).
fn check_chunk(body: &[u8], limit: u64) -> std::result::Result<(), String> {
    let word =
        |r: std::ops::Range<usize>| body.get(r).map(|b| b.iter().rev().fold(0u64, |w, &x| w << 8 | u64::from(x)));
    let (Some(claim), Some(crc), Some((compression, data))) = (word(16..24), word(24..28), chunk_data(body)) else {
        return Err("a chunk with a cut header".into());
    };
    if claim > limit {
        return Err(format!(
            "a chunk that claims {} bytes uncompressed, above the memory limit of {}",
            short(claim as f64),
            short(limit as f64)
        ));
    }
    let records = decompress(compression, data, claim).map_err(|e| e.message().to_string())?;
    if records.len() as u64 != claim {
        return Err(format!("a chunk that decompresses to {} bytes, not the {claim} of its header", records.len()));
    }
    if crc != 0 && u64::from(crc32fast::hash(&records)) != crc {
        return Err("a chunk whose CRC does not match".into());
    }
    let mut at = 0;
    while at < records.len() {
        at = frame(&records, at).ok_or("a chunk whose last record runs past its end")?.2;
    }
    Ok(())
}

/// The compression and compressed bytes of a chunk record's body, which may be cut short.
fn chunk_data(body: &[u8]) -> Option<(&str, &[u8])> {
    let name_len = u32::from_le_bytes(body.get(28..32)?.try_into().ok()?) as usize;
    let name = std::str::from_utf8(body.get(32..32 + name_len)?).ok()?;
    let data = body.get(32 + name_len + 8..)?;
    Some((name, data))
}

/// Decodes up to `limit` bytes of `data` compressed with `compression`, as far as it goes: a
/// cut zstd stream gives the bytes of its whole blocks.
fn decompress(compression: &str, data: &[u8], limit: u64) -> Result<Vec<u8>> {
    let mut out = Vec::new();
    match compression {
        "" => out.extend_from_slice(&data[..data.len().min(limit as usize)]),
        "zstd" => {
            let decoder = zstd::stream::read::Decoder::new(data)
                .map_err(|e| Error::new(ErrorKind::Internal, format!("zstd decoder: {e}")))?;
            let mut limited = decoder.take(limit);
            let mut block = vec![0u8; 1 << 16];
            loop {
                match limited.read(&mut block) {
                    Ok(0) | Err(_) => break,
                    Ok(n) => out.extend_from_slice(&block[..n]),
                }
            }
        }
        other => return Err(Error::invalid(format!("chunk compression {other:?} is not supported (zstd or none)"))),
    }
    Ok(out)
}

impl Salvage {
    /// Decodes a chunk's records within the budget.
    fn decompress(&mut self, compression: &str, data: &[u8]) -> Option<Vec<u8>> {
        let out = decompress(compression, data, self.budget).ok()?;
        self.budget -= out.len() as u64;
        Some(out)
    }

    /// Keeps the schema, channel and message records of `buf` (a chunk's records) in order,
    /// stopping at the first one that is cut or does not parse; `cut` marks a cut chunk's prefix.
    fn take_records(&mut self, buf: &[u8], cut: bool) {
        let mut at = 0;
        while let Some((opcode, body, next)) = frame(buf, at) {
            // A chunk inside a chunk is not MCAP (and would let a file nest without bound).
            if opcode != op::CHUNK && !self.take(opcode, body, cut) {
                return;
            }
            at = next;
        }
    }

    /// Keeps one record; false when it does not parse.
    fn take(&mut self, opcode: u8, body: &[u8], cut: bool) -> bool {
        use mcap::records::Record;
        let Ok(record) = mcap::parse_record(opcode, body) else { return false };
        match record {
            Record::Header(h) => (self.library, self.profile) = (h.library, h.profile),
            Record::Schema { header, data } => {
                self.schemas.insert(header.id, (header.name, header.encoding, data.into_owned()));
            }
            Record::Channel(c) => {
                self.channels.insert(c.id, c);
            }
            Record::Message { header, data } => {
                if self.channels.contains_key(&header.channel_id) {
                    self.messages.push((header, data.into_owned()));
                    self.report.from_cut_chunk += usize::from(cut);
                } else {
                    self.report.dropped += 1;
                }
            }
            Record::Chunk { header, data } => self.take_chunk(&header.compression, &data, header.uncompressed_crc),
            _ => {}
        }
        true
    }

    /// Keeps a complete chunk's records when its CRC (if any) matches; counts its messages as
    /// dropped otherwise.
    fn take_chunk(&mut self, compression: &str, data: &[u8], crc: u32) {
        let Some(records) = self.decompress(compression, data) else { return };
        if crc == 0 || crc32fast::hash(&records) == crc {
            self.take_records(&records, false);
            return;
        }
        let mut at = 0;
        while let Some((opcode, _, next)) = frame(&records, at) {
            self.report.dropped += usize::from(opcode == op::MESSAGE);
            at = next;
        }
    }

    /// Walks the file's top-level records up to the data end or the first damage.
    fn walk(&mut self, buf: &[u8]) {
        let mut at = mcap::MAGIC.len();
        loop {
            let Some((opcode, body, next)) = frame(buf, at) else {
                self.take_cut(buf, at);
                break;
            };
            if opcode == op::DATA_END || opcode == op::FOOTER {
                self.report.complete = true;
                break;
            }
            if !self.take(opcode, body, false) {
                self.report.dropped_bytes = (buf.len() - at) as u64;
                break;
            }
            at = next;
        }
    }

    /// The record at `at` runs past the end of the file: keeps what a cut chunk still holds.
    fn take_cut(&mut self, buf: &[u8], at: usize) {
        self.report.dropped_bytes = (buf.len() - at) as u64;
        if buf.get(at) != Some(&op::CHUNK) {
            return;
        }
        let body = buf.get(at + 9..).unwrap_or_default();
        if let Some(records) = chunk_data(body).and_then(|(c, data)| self.decompress(c, data)) {
            self.take_records(&records, true);
        }
    }

    /// Writes the kept records as a complete MCAP file at `output`.
    fn write(&mut self, output: &Path) -> Result<()> {
        let io = |e: &dyn std::fmt::Display| Error::new(ErrorKind::Io, format!("{}: {e}", output.display()));
        let file = std::fs::File::create(output).map_err(|e| io(&e))?;
        let opts = writer::write_options().profile(self.profile.clone()).library(self.library.clone());
        let mut w = opts.create(std::io::BufWriter::new(file)).map_err(|e| io(&e))?;
        for (&id, (name, encoding, data)) in &self.schemas {
            if id != 0 {
                w.add_schema_with_id(id, name, encoding, data).map_err(|e| io(&e))?;
            }
        }
        for (&id, c) in &self.channels {
            let schema = if self.schemas.contains_key(&c.schema_id) { c.schema_id } else { 0 };
            w.add_channel_with_id(id, schema, &c.topic, &c.message_encoding, &c.metadata).map_err(|e| io(&e))?;
        }
        for (header, data) in &self.messages {
            w.write_to_known_channel(header, data).map_err(|e| io(&e))?;
        }
        self.report.kept = self.messages.len();
        w.finish().map_err(|e| io(&e))?;
        std::io::Write::flush(&mut w.into_inner()).map_err(|e| io(&e))
    }
}

/// Rewrites the MCAP file `input` (complete or cut short at any byte) into a complete, indexed
/// MCAP file `output` holding every whole schema, channel and message record that `input`
/// still holds, in order. `output` may be `input`: the input is read whole first.
pub fn recover(input: &Path, output: &Path) -> Result<Recovered> {
    let buf = std::fs::read(input).map_err(|e| Error::new(ErrorKind::Io, format!("{}: {e}", input.display())))?;
    if !buf.starts_with(mcap::MAGIC) {
        return Err(Error::invalid(format!(
            "{}: not an MCAP file (it does not start with the MCAP magic bytes)",
            input.display()
        )));
    }
    let budget = crate::config::memory_limit(None)?.bytes;
    let mut salvage = Salvage { budget, ..Salvage::default() };
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| salvage.walk(&buf))).map_err(|_| {
        Error::new(ErrorKind::Internal, format!("{}: the MCAP parser panicked on this file", input.display()))
    })?;
    salvage.write(output)?;
    Ok(salvage.report)
}
