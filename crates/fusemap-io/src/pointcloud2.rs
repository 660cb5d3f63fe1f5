//! ROS 2 `sensor_msgs/msg/PointCloud2` messages in CDR, the encoding of ROS 2 bags recorded
//! to MCAP. A message is a 4-byte encapsulation header (`00 01` little-endian, `00 00`
//! big-endian) and then, each primitive aligned to its size from the end of that header:
//! `header` (`int32 sec`, `uint32 nanosec`, `string frame_id`), `uint32 height`,
//! `uint32 width`, `PointField[] fields` (`string name`, `uint32 offset`, `uint8 datatype`,
//! `uint32 count`), `bool is_bigendian`, `uint32 point_step`, `uint32 row_step`,
//! `uint8[] data`, `bool is_dense`. Strings are a `uint32` length counting a closing NUL,
//! then the bytes.

/// The decoded message (the points stay packed in `data`).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PointCloud2 {
    pub stamp_ns: u64,
    pub frame_id: String,
    pub width: u32,
    pub height: u32,
    /// `(name, byte offset, datatype)`; datatypes as ROS numbers them: 1 int8, 2 uint8,
    /// 3 int16, 4 uint16, 5 int32, 6 uint32, 7 float32, 8 float64.
    pub fields: Vec<(String, u32, u8)>,
    pub is_bigendian: bool,
    pub point_step: u32,
    pub data: Vec<u8>,
}

/// The schema name ROS 2 gives the message.
pub(crate) const SCHEMA: &str = "sensor_msgs/msg/PointCloud2";

/// A CDR reader: alignment counts from the end of the encapsulation header.
struct Cdr<'a> {
    b: &'a [u8],
    at: usize,
    little: bool,
}

impl<'a> Cdr<'a> {
    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], String> {
        let s = self
            .b
            .get(self.at..self.at.saturating_add(n))
            .ok_or_else(|| format!("the message ends inside {what}"))?;
        self.at += n;
        Ok(s)
    }
    fn align(&mut self, n: usize) {
        let rel = self.at - 4;
        self.at += (n - rel % n) % n;
    }
    fn u8(&mut self, what: &str) -> Result<u8, String> {
        Ok(self.take(1, what)?[0])
    }
    fn u32(&mut self, what: &str) -> Result<u32, String> {
        self.align(4);
        let b: [u8; 4] = self
            .take(4, what)?
            .try_into()
            .map_err(|_| what.to_owned())?;
        Ok(if self.little {
            u32::from_le_bytes(b)
        } else {
            u32::from_be_bytes(b)
        })
    }
    fn string(&mut self, what: &str) -> Result<String, String> {
        let n = self.u32(what)? as usize;
        let raw = self.take(n, what)?;
        let text = raw.strip_suffix(&[0]).unwrap_or(raw);
        String::from_utf8(text.to_vec()).map_err(|_| format!("{what} is not UTF-8"))
    }
}

/// Decodes a CDR `PointCloud2`; the error says which part is cut short or malformed.
pub(crate) fn decode(payload: &[u8]) -> Result<PointCloud2, String> {
    let little = match payload.get(..2) {
        Some([0, 1]) => true,
        Some([0, 0]) => false,
        _ => return Err("not a CDR message (bad encapsulation header)".into()),
    };
    let mut c = Cdr {
        b: payload,
        at: 4,
        little,
    };
    if payload.len() < 4 {
        return Err("the message ends inside its encapsulation header".into());
    }
    let sec = c.u32("header.stamp.sec")? as i32;
    let nanosec = c.u32("header.stamp.nanosec")?;
    if sec < 0 || nanosec >= 1_000_000_000 {
        return Err(format!("stamp {sec} s {nanosec} ns is not a valid time"));
    }
    let frame_id = c.string("header.frame_id")?;
    let height = c.u32("height")?;
    let width = c.u32("width")?;
    let n = c.u32("fields")? as usize;
    // Each field takes at least 13 bytes: refuse a count the message cannot hold.
    if n > payload.len() / 13 {
        return Err(format!("{n} fields cannot fit in {} bytes", payload.len()));
    }
    let mut fields = Vec::with_capacity(n);
    for _ in 0..n {
        let name = c.string("a field name")?;
        let offset = c.u32("a field offset")?;
        let datatype = c.u8("a field datatype")?;
        let _count = c.u32("a field count")?;
        fields.push((name, offset, datatype));
    }
    let is_bigendian = c.u8("is_bigendian")? != 0;
    let point_step = c.u32("point_step")?;
    let _row_step = c.u32("row_step")?;
    let len = c.u32("data")? as usize;
    let data = c.take(len, "data")?.to_vec();
    Ok(PointCloud2 {
        stamp_ns: sec as u64 * 1_000_000_000 + u64::from(nanosec),
        frame_id,
        width,
        height,
        fields,
        is_bigendian,
        point_step,
        data,
    })
}

/// Encodes `m` as little-endian CDR, as a ROS 2 recorder does.
#[cfg(test)]
pub(crate) fn encode(m: &PointCloud2) -> Vec<u8> {
    let mut b = vec![0u8, 1, 0, 0];
    let align = |b: &mut Vec<u8>, n: usize| {
        while !(b.len() - 4).is_multiple_of(n) {
            b.push(0);
        }
    };
    let u32 = |b: &mut Vec<u8>, v: u32| {
        align(b, 4);
        b.extend_from_slice(&v.to_le_bytes());
    };
    let string = |b: &mut Vec<u8>, s: &str| {
        u32(b, s.len() as u32 + 1);
        b.extend_from_slice(s.as_bytes());
        b.push(0);
    };
    u32(&mut b, (m.stamp_ns / 1_000_000_000) as u32);
    u32(&mut b, (m.stamp_ns % 1_000_000_000) as u32);
    string(&mut b, &m.frame_id);
    u32(&mut b, m.height);
    u32(&mut b, m.width);
    u32(&mut b, m.fields.len() as u32);
    for (name, offset, datatype) in &m.fields {
        string(&mut b, name);
        u32(&mut b, *offset);
        b.push(*datatype);
        u32(&mut b, 1);
    }
    b.push(u8::from(m.is_bigendian));
    u32(&mut b, m.point_step);
    u32(&mut b, m.point_step * m.width);
    u32(&mut b, m.data.len() as u32);
    b.extend_from_slice(&m.data);
    b.push(1);
    b
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_round_trip_and_bad_ones_are_refused() {
        let m = PointCloud2 {
            stamp_ns: 1_700_000_000_250_000_000,
            frame_id: "radar_front".into(),
            width: 2,
            height: 1,
            fields: vec![("x".into(), 0, 7), ("y".into(), 4, 7), ("v".into(), 8, 8)],
            is_bigendian: false,
            point_step: 16,
            data: (0..32).collect(),
        };
        let bytes = encode(&m);
        // The field name "x" (length 2 with its NUL) pads to the next uint32.
        assert_eq!(decode(&bytes).unwrap(), m);
        for cut in [3, 10, 30, bytes.len() - 20] {
            assert!(decode(&bytes[..cut]).is_err(), "cut at {cut}");
        }
        let mut bad = bytes.clone();
        bad[1] = 7;
        assert!(decode(&bad).unwrap_err().contains("encapsulation"));
    }
}
