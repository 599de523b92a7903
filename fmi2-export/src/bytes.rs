//! Little-endian byte encoding for the portable FMU-state format.

/// Appends little-endian fields to a buffer.
#[derive(Debug, Default)]
pub struct ByteWriter {
    pub bytes: Vec<u8>,
}

impl ByteWriter {
    pub fn new() -> Self {
        Self::default()
    }
    pub fn u8(&mut self, v: u8) {
        self.bytes.push(v);
    }
    pub fn bool(&mut self, v: bool) {
        self.bytes.push(v as u8);
    }
    pub fn u16(&mut self, v: u16) {
        self.bytes.extend_from_slice(&v.to_le_bytes());
    }
    pub fn u32(&mut self, v: u32) {
        self.bytes.extend_from_slice(&v.to_le_bytes());
    }
    pub fn i32(&mut self, v: i32) {
        self.bytes.extend_from_slice(&v.to_le_bytes());
    }
    pub fn u64(&mut self, v: u64) {
        self.bytes.extend_from_slice(&v.to_le_bytes());
    }
    pub fn f64(&mut self, v: f64) {
        self.bytes.extend_from_slice(&v.to_le_bytes());
    }
    pub fn f64s(&mut self, v: &[f64]) {
        v.iter().for_each(|&x| self.f64(x));
    }
    /// A length-prefixed byte string.
    pub fn blob(&mut self, v: &[u8]) {
        self.u32(v.len() as u32);
        self.bytes.extend_from_slice(v);
    }
}

/// Reads little-endian fields; every read fails cleanly on truncated input.
#[derive(Debug)]
pub struct ByteReader<'a> {
    bytes: &'a [u8],
}

pub type ReadResult<T> = Result<T, String>;

impl<'a> ByteReader<'a> {
    pub fn new(bytes: &'a [u8]) -> Self {
        ByteReader { bytes }
    }

    fn take<const K: usize>(&mut self) -> ReadResult<[u8; K]> {
        if self.bytes.len() < K {
            return Err("truncated FMU state".to_string());
        }
        let (head, rest) = self.bytes.split_at(K);
        self.bytes = rest;
        Ok(head.try_into().expect("split_at gives K bytes"))
    }

    pub fn u8(&mut self) -> ReadResult<u8> {
        Ok(self.take::<1>()?[0])
    }
    pub fn bool(&mut self) -> ReadResult<bool> {
        match self.u8()? {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(format!("invalid boolean byte {b} in FMU state")),
        }
    }
    pub fn u16(&mut self) -> ReadResult<u16> {
        Ok(u16::from_le_bytes(self.take()?))
    }
    pub fn u32(&mut self) -> ReadResult<u32> {
        Ok(u32::from_le_bytes(self.take()?))
    }
    pub fn i32(&mut self) -> ReadResult<i32> {
        Ok(i32::from_le_bytes(self.take()?))
    }
    pub fn u64(&mut self) -> ReadResult<u64> {
        Ok(u64::from_le_bytes(self.take()?))
    }
    pub fn f64(&mut self) -> ReadResult<f64> {
        Ok(f64::from_le_bytes(self.take()?))
    }
    pub fn f64s<const K: usize>(&mut self) -> ReadResult<[f64; K]> {
        let mut out = [0.0; K];
        for x in &mut out {
            *x = self.f64()?;
        }
        Ok(out)
    }
    pub fn blob(&mut self) -> ReadResult<&'a [u8]> {
        let n = self.u32()? as usize;
        if self.bytes.len() < n {
            return Err("truncated FMU state".to_string());
        }
        let (head, rest) = self.bytes.split_at(n);
        self.bytes = rest;
        Ok(head)
    }
    /// Succeeds only if every byte was consumed.
    pub fn finish(self) -> ReadResult<()> {
        if self.bytes.is_empty() {
            Ok(())
        } else {
            Err(format!(
                "{} unexpected trailing bytes in FMU state",
                self.bytes.len()
            ))
        }
    }
}
