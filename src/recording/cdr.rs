//! OMG CDR, little endian, as ROS 2 serialises messages (`rmw`'s "cdr" message encoding in
//! MCAP): a 4-byte encapsulation header (`00 01 00 00`), then each field aligned to its own
//! size (an 8-byte double to 8), counted from the byte after the header. Strings are a `u32`
//! length that counts the terminating NUL, the bytes and the NUL; sequences a `u32` count and
//! the elements. Only what the messages of [`super::messages`] use is here.

use crate::error::{Error, Result};

/// The encapsulation header of little-endian plain CDR (`CDR_LE`).
const HEADER_LE: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// The most elements a decoded sequence or string may claim: a corrupt count fails here
/// instead of allocating gigabytes.
const MAX_LEN: usize = 1 << 20;

/// Serialises one message.
#[derive(Debug)]
pub struct CdrWriter {
    buf: Vec<u8>,
}

impl Default for CdrWriter {
    fn default() -> Self {
        CdrWriter::new()
    }
}

impl CdrWriter {
    /// An empty message (the header written).
    pub fn new() -> CdrWriter {
        CdrWriter {
            buf: HEADER_LE.to_vec(),
        }
    }

    fn align(&mut self, n: usize) {
        let at = self.buf.len() - HEADER_LE.len();
        let pad = (n - at % n) % n;
        self.buf.resize(self.buf.len() + pad, 0);
    }

    /// An `uint8`.
    pub fn u8(&mut self, v: u8) {
        self.buf.push(v);
    }

    /// An `uint32`.
    pub fn u32(&mut self, v: u32) {
        self.align(4);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    /// An `int32`.
    pub fn i32(&mut self, v: i32) {
        self.align(4);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    /// A `float32`.
    pub fn f32(&mut self, v: f32) {
        self.align(4);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    /// A `float64`.
    pub fn f64(&mut self, v: f64) {
        self.align(8);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    /// A `string`.
    pub fn string(&mut self, s: &str) {
        self.u32(s.len() as u32 + 1);
        self.buf.extend_from_slice(s.as_bytes());
        self.buf.push(0);
    }

    /// The length of a sequence that follows.
    pub fn len(&mut self, n: usize) {
        self.u32(n as u32);
    }

    /// The serialised message.
    pub fn finish(self) -> Vec<u8> {
        self.buf
    }
}

/// Reads one message; every read checks the bounds and names what it was reading.
#[derive(Debug)]
pub struct CdrReader<'a> {
    data: &'a [u8],
    at: usize,
    /// The message type, for errors.
    what: &'a str,
}

impl<'a> CdrReader<'a> {
    /// A reader of `data`, a message of type `what` (for errors): checks the header.
    pub fn new(data: &'a [u8], what: &'a str) -> Result<CdrReader<'a>> {
        match data.get(..4) {
            Some(h) if h[1] == 0x01 && h[0] == 0x00 => Ok(CdrReader { data, at: 4, what }),
            Some(h) if h[1] == 0x00 && h[0] == 0x00 => Err(Error::invalid(
                what,
                "big-endian CDR is not supported (ROS 2 writes little endian)",
            )),
            _ => Err(Error::invalid(
                what,
                "not a CDR message (no little-endian encapsulation header)",
            )),
        }
    }

    fn align(&mut self, n: usize) {
        let at = self.at - 4;
        self.at += (n - at % n) % n;
    }

    fn take(&mut self, n: usize) -> Result<&'a [u8]> {
        let end = self.at.checked_add(n).filter(|&e| e <= self.data.len());
        let Some(end) = end else {
            return Err(Error::invalid(
                self.what,
                format!(
                    "message ends early: {n} bytes wanted at byte {} of {}",
                    self.at,
                    self.data.len()
                ),
            ));
        };
        let s = &self.data[self.at..end];
        self.at = end;
        Ok(s)
    }

    fn array<const N: usize>(&mut self) -> Result<[u8; N]> {
        self.align(N);
        let s = self.take(N)?;
        let mut a = [0; N];
        a.copy_from_slice(s);
        Ok(a)
    }

    /// An `uint8`.
    pub fn u8(&mut self) -> Result<u8> {
        Ok(self.take(1)?[0])
    }

    /// An `uint32`.
    pub fn u32(&mut self) -> Result<u32> {
        Ok(u32::from_le_bytes(self.array()?))
    }

    /// An `int32`.
    pub fn i32(&mut self) -> Result<i32> {
        Ok(i32::from_le_bytes(self.array()?))
    }

    /// A `float32`.
    pub fn f32(&mut self) -> Result<f32> {
        Ok(f32::from_le_bytes(self.array()?))
    }

    /// A `float64`.
    pub fn f64(&mut self) -> Result<f64> {
        Ok(f64::from_le_bytes(self.array()?))
    }

    /// The length of a sequence that follows, at most [`MAX_LEN`].
    pub fn len(&mut self) -> Result<usize> {
        let n = self.u32()? as usize;
        if n > MAX_LEN {
            return Err(Error::invalid(
                self.what,
                format!("a sequence claims {n} elements (at most {MAX_LEN})"),
            ));
        }
        Ok(n)
    }

    /// A `string` (UTF-8; the terminating NUL dropped).
    pub fn string(&mut self) -> Result<String> {
        let n = self.len()?;
        let bytes = self.take(n)?;
        let text = bytes.strip_suffix(&[0]).unwrap_or(bytes);
        String::from_utf8(text.to_vec())
            .map_err(|_| Error::invalid(self.what, "a string is not UTF-8"))
    }

    /// A sequence of `float64`.
    pub fn f64s(&mut self) -> Result<Vec<f64>> {
        let n = self.len()?;
        (0..n).map(|_| self.f64()).collect()
    }

    /// A sequence of `float32`.
    pub fn f32s(&mut self) -> Result<Vec<f32>> {
        let n = self.len()?;
        (0..n).map(|_| self.f32()).collect()
    }

    /// A sequence of `uint8`.
    pub fn u8s(&mut self) -> Result<Vec<u8>> {
        let n = self.len()?;
        Ok(self.take(n)?.to_vec())
    }

    /// A sequence of `string`.
    pub fn strings(&mut self) -> Result<Vec<String>> {
        let n = self.len()?;
        (0..n).map(|_| self.string()).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_are_aligned_from_after_the_header() {
        let mut w = CdrWriter::new();
        w.u8(7);
        w.f64(1.5);
        w.string("ab");
        w.f32(2.0);
        let b = w.finish();
        // Header, u8 at 0, 7 bytes of padding, f64 at 8..16, u32 length 3 at 16, "ab\0" at
        // 20..23, one byte of padding, f32 at 24..28.
        assert_eq!(&b[..4], &[0, 1, 0, 0]);
        assert_eq!(b.len(), 4 + 28);
        assert_eq!(b[4], 7);
        assert_eq!(&b[12..20], &1.5f64.to_le_bytes());
        assert_eq!(&b[20..24], &3u32.to_le_bytes());
        assert_eq!(&b[24..27], b"ab\0");
        assert_eq!(&b[28..32], &2.0f32.to_le_bytes());
        let mut r = CdrReader::new(&b, "test").unwrap();
        assert_eq!(r.u8().unwrap(), 7);
        assert_eq!(r.f64().unwrap(), 1.5);
        assert_eq!(r.string().unwrap(), "ab");
        assert_eq!(r.f32().unwrap(), 2.0);
        assert!(r.u8().is_err(), "reading past the end is an error");
    }

    #[test]
    fn corrupt_lengths_are_errors_not_allocations() {
        let mut w = CdrWriter::new();
        w.u32(u32::MAX);
        let b = w.finish();
        let err = CdrReader::new(&b, "sensor_msgs/msg/JointState")
            .unwrap()
            .f64s()
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("JointState") && err.contains("elements"),
            "{err}"
        );
        let mut w = CdrWriter::new();
        w.u32(100);
        let b = w.finish();
        assert!(CdrReader::new(&b, "t").unwrap().u8s().is_err());
        assert!(CdrReader::new(&[0, 0, 0, 0], "t").is_err(), "big endian");
        assert!(CdrReader::new(&[1], "t").is_err());
    }
}
