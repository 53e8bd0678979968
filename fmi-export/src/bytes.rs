//! A little-endian byte format for serialized FMU states, with bounds-checked reads.

/// Appends values to a byte buffer.
#[derive(Debug, Default)]
pub struct ByteWriter {
    pub bytes: Vec<u8>,
}

impl ByteWriter {
    pub fn u8(&mut self, v: u8) {
        self.bytes.push(v);
    }
    pub fn u32(&mut self, v: u32) {
        self.bytes.extend_from_slice(&v.to_le_bytes());
    }
    pub fn u64(&mut self, v: u64) {
        self.bytes.extend_from_slice(&v.to_le_bytes());
    }
    pub fn i32(&mut self, v: i32) {
        self.bytes.extend_from_slice(&v.to_le_bytes());
    }
    pub fn f64(&mut self, v: f64) {
        self.bytes.extend_from_slice(&v.to_bits().to_le_bytes());
    }
    pub fn bool(&mut self, v: bool) {
        self.u8(v as u8);
    }
    pub fn str(&mut self, v: &str) {
        self.u64(v.len() as u64);
        self.bytes.extend_from_slice(v.as_bytes());
    }
    pub fn f64s(&mut self, v: &[f64]) {
        for x in v {
            self.f64(*x);
        }
    }
}

/// Reads values back; every read fails cleanly past the end.
#[derive(Debug)]
pub struct ByteReader<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> ByteReader<'a> {
    pub fn new(bytes: &'a [u8]) -> Self {
        ByteReader { bytes, pos: 0 }
    }

    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        let end = self.pos.checked_add(n).filter(|&e| e <= self.bytes.len());
        match end {
            Some(end) => {
                let s = &self.bytes[self.pos..end];
                self.pos = end;
                Ok(s)
            }
            None => Err(format!(
                "the state is truncated at byte {} (wanted {n} more)",
                self.pos
            )),
        }
    }

    fn array<const N: usize>(&mut self) -> Result<[u8; N], String> {
        let mut a = [0u8; N];
        a.copy_from_slice(self.take(N)?);
        Ok(a)
    }

    pub fn u8(&mut self) -> Result<u8, String> {
        Ok(self.array::<1>()?[0])
    }
    pub fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.array()?))
    }
    pub fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.array()?))
    }
    pub fn i32(&mut self) -> Result<i32, String> {
        Ok(i32::from_le_bytes(self.array()?))
    }
    pub fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_bits(u64::from_le_bytes(self.array()?)))
    }
    pub fn bool(&mut self) -> Result<bool, String> {
        match self.u8()? {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(format!("byte {b} at {} is not a Boolean", self.pos - 1)),
        }
    }
    pub fn str(&mut self) -> Result<String, String> {
        let n = self.u64()?;
        let n = usize::try_from(n).map_err(|_| "string length overflows".to_owned())?;
        let s = self.take(n)?;
        String::from_utf8(s.to_vec()).map_err(|_| format!("invalid UTF-8 before byte {}", self.pos))
    }
    pub fn f64s<const N: usize>(&mut self) -> Result<[f64; N], String> {
        let mut a = [0.0; N];
        for x in a.iter_mut() {
            *x = self.f64()?;
        }
        Ok(a)
    }
    /// Bytes not read yet.
    pub fn remaining(&self) -> usize {
        self.bytes.len() - self.pos
    }
}

/// FNV-1a, 64 bit: the checksum of serialized states and the GUID hash.
pub fn fnv1a64(bytes: &[u8], seed: u64) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64 ^ seed;
    for b in bytes {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_round_trip_and_truncation_is_an_error() {
        let mut w = ByteWriter::default();
        w.f64(-0.0);
        w.f64(f64::MIN_POSITIVE);
        w.i32(-7);
        w.bool(true);
        w.str("p_1 ä");
        let mut r = ByteReader::new(&w.bytes);
        assert_eq!(r.f64().map(f64::to_bits), Ok((-0.0f64).to_bits()));
        assert_eq!(r.f64(), Ok(f64::MIN_POSITIVE));
        assert_eq!(r.i32(), Ok(-7));
        assert_eq!(r.bool(), Ok(true));
        assert_eq!(r.str().as_deref(), Ok("p_1 ä"));
        assert_eq!(r.remaining(), 0);
        let mut short = ByteReader::new(&w.bytes[..w.bytes.len() - 1]);
        for _ in 0..4 {
            let _ = short.u8();
        }
        let mut short = ByteReader::new(&w.bytes[..3]);
        assert!(short.f64().is_err_and(|e| e.contains("truncated")));
    }

    #[test]
    fn checksum_changes_with_one_bit() {
        let a = fnv1a64(b"HydraulicServo", 0);
        let b = fnv1a64(b"HydraulicServp", 0);
        assert_ne!(a, b);
        assert_ne!(fnv1a64(b"x", 0), fnv1a64(b"x", 1));
    }
}
