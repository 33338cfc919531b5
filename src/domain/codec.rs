//! Bytes in and out for datasets: a bounds-checked reader that names what it was reading when the
//! bytes ran out, and the error a domain's decoder returns (the dataset layer adds the file).

/// Why bytes did not decode.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum CodecError {
    /// The bytes ended at `at` while reading `what`.
    Truncated { at: usize, what: String },
    /// The bytes are there but mean nothing valid.
    Corrupt(String),
}

/// A little-endian reader over `bytes`, from `at`.
pub struct Reader<'a> {
    pub bytes: &'a [u8],
    pub at: usize,
}

impl<'a> Reader<'a> {
    pub fn new(bytes: &'a [u8], at: usize) -> Reader<'a> {
        Reader { bytes, at }
    }
    pub fn take(&mut self, n: usize, what: &dyn Fn() -> String) -> Result<&'a [u8], CodecError> {
        if self.bytes.len() - self.at < n {
            return Err(CodecError::Truncated {
                at: self.bytes.len(),
                what: what(),
            });
        }
        let s = &self.bytes[self.at..self.at + n];
        self.at += n;
        Ok(s)
    }
    pub fn u8(&mut self, what: &dyn Fn() -> String) -> Result<u8, CodecError> {
        Ok(self.take(1, what)?[0])
    }
    pub fn u16(&mut self, what: &dyn Fn() -> String) -> Result<u16, CodecError> {
        Ok(u16::from_le_bytes(
            self.take(2, what)?.try_into().unwrap_or_default(),
        ))
    }
    pub fn u32(&mut self, what: &dyn Fn() -> String) -> Result<u32, CodecError> {
        Ok(u32::from_le_bytes(
            self.take(4, what)?.try_into().unwrap_or_default(),
        ))
    }
    pub fn u64(&mut self, what: &dyn Fn() -> String) -> Result<u64, CodecError> {
        Ok(u64::from_le_bytes(
            self.take(8, what)?.try_into().unwrap_or_default(),
        ))
    }
}
