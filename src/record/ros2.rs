//! ROS 2 messages in a rosbag2 MCAP (`ros2msg` schemas, CDR encoding): the camera frames of
//! `sensor_msgs/msg/CompressedImage` and `sensor_msgs/msg/Image`, and the velocity of
//! `nav_msgs/msg/Odometry` and `geometry_msgs/msg/TwistStamped`. A plain little CDR reader:
//! the 4-byte encapsulation header, then fields aligned to their size from the payload start.

/// A CDR payload that does not hold the message its schema names.
#[derive(Debug, thiserror::Error)]
#[error("bad CDR {what}: {why}")]
pub struct CdrError {
    pub what: &'static str,
    pub why: String,
}

struct Cdr<'a> {
    b: &'a [u8],
    at: usize,
    little: bool,
    what: &'static str,
}

impl<'a> Cdr<'a> {
    fn new(b: &'a [u8], what: &'static str) -> Result<Self, CdrError> {
        if b.len() < 4 {
            return Err(CdrError {
                what,
                why: "shorter than its header".into(),
            });
        }
        // 0x00 0x00: CDR big endian, 0x00 0x01: CDR little endian.
        let little = match (b[0], b[1]) {
            (0, 1) | (0, 3) => true,
            (0, 0) | (0, 2) => false,
            _ => {
                return Err(CdrError {
                    what,
                    why: format!("unknown encapsulation {:02x}{:02x}", b[0], b[1]),
                });
            }
        };
        Ok(Self {
            b: &b[4..],
            at: 0,
            little,
            what,
        })
    }

    fn err(&self, why: &str) -> CdrError {
        CdrError {
            what: self.what,
            why: format!("{why} at byte {}", self.at + 4),
        }
    }

    fn take(&mut self, n: usize, align: usize) -> Result<&'a [u8], CdrError> {
        self.at = self.at.div_ceil(align) * align;
        let s = self
            .b
            .get(self.at..self.at + n)
            .ok_or_else(|| self.err("ends early"))?;
        self.at += n;
        Ok(s)
    }

    fn u32(&mut self) -> Result<u32, CdrError> {
        let s: [u8; 4] = self.take(4, 4)?.try_into().unwrap();
        Ok(if self.little {
            u32::from_le_bytes(s)
        } else {
            u32::from_be_bytes(s)
        })
    }

    fn f64(&mut self) -> Result<f64, CdrError> {
        let s: [u8; 8] = self.take(8, 8)?.try_into().unwrap();
        Ok(if self.little {
            f64::from_le_bytes(s)
        } else {
            f64::from_be_bytes(s)
        })
    }

    fn u8(&mut self) -> Result<u8, CdrError> {
        Ok(self.take(1, 1)?[0])
    }

    fn bytes(&mut self) -> Result<&'a [u8], CdrError> {
        let n = self.u32()? as usize;
        self.take(n, 1)
    }

    fn string(&mut self) -> Result<String, CdrError> {
        let s = self.bytes()?;
        Ok(String::from_utf8_lossy(s.strip_suffix(&[0]).unwrap_or(s)).into_owned())
    }

    /// std_msgs/Header: stamp (int32 sec, uint32 nanosec), frame_id.
    fn header(&mut self) -> Result<(), CdrError> {
        self.u32()?;
        self.u32()?;
        self.string()?;
        Ok(())
    }
}

/// The encoded image (JPEG or PNG) of a `sensor_msgs/msg/CompressedImage`.
pub fn compressed_image(b: &[u8]) -> Result<Vec<u8>, CdrError> {
    let mut c = Cdr::new(b, "sensor_msgs/msg/CompressedImage")?;
    c.header()?;
    c.string()?; // format
    Ok(c.bytes()?.to_vec())
}

/// The frame of a `sensor_msgs/msg/Image` (rgb8, bgr8, rgba8, bgra8, mono8).
pub fn raw_image(b: &[u8]) -> Result<image::RgbImage, CdrError> {
    let mut c = Cdr::new(b, "sensor_msgs/msg/Image")?;
    c.header()?;
    let (h, w) = (c.u32()?, c.u32()?);
    let enc = c.string()?;
    c.u8()?; // is_bigendian
    let step = c.u32()? as usize;
    let data = c.bytes()?;
    let ch = match enc.as_str() {
        "rgb8" | "bgr8" => 3,
        "rgba8" | "bgra8" => 4,
        "mono8" => 1,
        e => return Err(c.err(&format!("unsupported encoding {e}"))),
    };
    if w == 0
        || h == 0
        || step < w as usize * ch
        || data.len() < step * (h as usize - 1) + w as usize * ch
    {
        return Err(c.err(&format!("{w}x{h} {enc} does not fit {} bytes", data.len())));
    }
    Ok(image::RgbImage::from_fn(w, h, |x, y| {
        let p = &data[y as usize * step + x as usize * ch..];
        match (enc.as_str(), ch) {
            (_, 1) => image::Rgb([p[0], p[0], p[0]]),
            ("bgr8" | "bgra8", _) => image::Rgb([p[2], p[1], p[0]]),
            _ => image::Rgb([p[0], p[1], p[2]]),
        }
    }))
}

/// geometry_msgs/Twist: (linear.x m/s, angular.z rad/s).
fn twist(c: &mut Cdr) -> Result<(f64, f64), CdrError> {
    let v = [c.f64()?, c.f64()?, c.f64()?, c.f64()?, c.f64()?, c.f64()?];
    Ok((v[0], v[5]))
}

/// (v, w) of a `nav_msgs/msg/Odometry`.
pub fn odometry(b: &[u8]) -> Result<(f64, f64), CdrError> {
    let mut c = Cdr::new(b, "nav_msgs/msg/Odometry")?;
    c.header()?;
    c.string()?; // child_frame_id
    for _ in 0..(7 + 36) {
        c.f64()?; // pose and its covariance
    }
    twist(&mut c)
}

/// (v, w) of a `geometry_msgs/msg/TwistStamped`.
pub fn twist_stamped(b: &[u8]) -> Result<(f64, f64), CdrError> {
    let mut c = Cdr::new(b, "geometry_msgs/msg/TwistStamped")?;
    c.header()?;
    twist(&mut c)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A little-endian CDR writer for the tests.
    struct W(Vec<u8>);
    impl W {
        fn new() -> Self {
            W(vec![0, 1, 0, 0])
        }
        fn pad(&mut self, a: usize) {
            while (self.0.len() - 4) % a != 0 {
                self.0.push(0);
            }
        }
        fn u32(&mut self, v: u32) {
            self.pad(4);
            self.0.extend(v.to_le_bytes());
        }
        fn f64(&mut self, v: f64) {
            self.pad(8);
            self.0.extend(v.to_le_bytes());
        }
        fn string(&mut self, s: &str) {
            self.u32(s.len() as u32 + 1);
            self.0.extend(s.as_bytes());
            self.0.push(0);
        }
        fn header(&mut self) {
            self.u32(12);
            self.u32(34);
            self.string("cam");
        }
    }

    #[test]
    fn compressed_image_raw_image_and_velocities_decode() {
        let mut w = W::new();
        w.header();
        w.string("jpeg");
        w.u32(3);
        w.0.extend([1, 2, 3]);
        assert_eq!(compressed_image(&w.0).unwrap(), vec![1, 2, 3]);
        let mut w = W::new();
        w.header();
        w.u32(1);
        w.u32(2);
        w.string("bgr8");
        w.0.push(0);
        w.u32(6);
        w.u32(6);
        w.0.extend([10, 20, 30, 40, 50, 60]);
        let img = raw_image(&w.0).unwrap();
        assert_eq!(img.get_pixel(0, 0).0, [30, 20, 10]);
        assert_eq!(img.get_pixel(1, 0).0, [60, 50, 40]);
        let mut w = W::new();
        w.header();
        for k in 0..6 {
            w.f64(k as f64);
        }
        assert_eq!(twist_stamped(&w.0).unwrap(), (0.0, 5.0));
        let mut w = W::new();
        w.header();
        w.string("base_link");
        for _ in 0..43 {
            w.f64(9.0);
        }
        for k in 0..6 {
            w.f64(0.5 * k as f64);
        }
        for _ in 0..36 {
            w.f64(0.0);
        }
        assert_eq!(odometry(&w.0).unwrap(), (0.0, 2.5));
        assert!(odometry(&w.0[..40]).is_err());
        assert!(compressed_image(&[9, 9, 0, 0, 1]).is_err());
    }
}
