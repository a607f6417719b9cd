//! Splitting a byte stream of concatenated PNG or JPEG images into single images: what
//! `ffmpeg -f image2pipe`, `gst-launch-1.0 ... ! jpegenc ! fdsink` and `rpicam-vid --codec
//! mjpeg -o -` write. PNG is framed by its chunks (up to `IEND`), JPEG by its marker segments
//! (their lengths, then the entropy-coded data up to `EOI`), so an EXIF thumbnail inside a
//! JPEG does not end it early. Bytes that start no image are skipped (counted), an image
//! larger than [`MAX_IMAGE`] is dropped, and memory stays bounded by one image.

/// The PNG signature.
const PNG_SIG: [u8; 8] = [0x89, b'P', b'N', b'G', b'\r', b'\n', 0x1a, b'\n'];

/// Largest encoded image accepted, bytes (a 4K PNG is about 25 MB).
pub const MAX_IMAGE: usize = 32 << 20;

/// What the splitter found.
#[derive(Debug, Clone, PartialEq)]
pub enum Piece {
    /// One complete encoded image.
    Image(Vec<u8>),
    /// Bytes that were not (or not all of) an image: skipped garbage, an image over
    /// [`MAX_IMAGE`], or a cut image at the end of the stream.
    Garbage(usize),
}

/// Incremental splitter: [`Splitter::push`] bytes as they arrive, take [`Piece`]s out.
#[derive(Debug, Default)]
pub struct Splitter {
    buf: Vec<u8>,
}

/// Where the image starting at 0 ends: Some(len) when complete, None when more bytes are
/// needed, Err(skip) when it is not a well-formed image after all.
type Scan = Result<Option<usize>, usize>;

fn be32(b: &[u8]) -> usize {
    u32::from_be_bytes([b[0], b[1], b[2], b[3]]) as usize
}

/// A PNG: the signature, then chunks (length, type, data, CRC) up to IEND.
fn scan_png(b: &[u8]) -> Scan {
    let mut i = PNG_SIG.len();
    loop {
        if b.len() < i + 8 {
            return Ok(None);
        }
        let len = be32(&b[i..]);
        if len > MAX_IMAGE {
            return Err(1);
        }
        let end = i + 12 + len;
        if b.len() < end {
            return Ok(None);
        }
        if &b[i + 4..i + 8] == b"IEND" {
            return Ok(Some(end));
        }
        i = end;
    }
}

/// A JPEG: SOI, marker segments with their lengths, and after each SOS the entropy-coded
/// data (where 0xFF is followed by 0x00 or a restart marker) up to the next marker; EOI ends.
fn scan_jpeg(b: &[u8]) -> Scan {
    let mut i = 2;
    loop {
        // Fill bytes 0xFF may precede a marker.
        while i < b.len() && b[i] == 0xFF && b.get(i + 1) == Some(&0xFF) {
            i += 1;
        }
        if b.len() < i + 2 {
            return Ok(None);
        }
        if b[i] != 0xFF {
            return Err(1);
        }
        let m = b[i + 1];
        match m {
            0xD9 => return Ok(Some(i + 2)),
            0x01 | 0xD0..=0xD7 => i += 2,
            _ => {
                if b.len() < i + 4 {
                    return Ok(None);
                }
                let len = u16::from_be_bytes([b[i + 2], b[i + 3]]) as usize;
                if len < 2 {
                    return Err(1);
                }
                i += 2 + len;
                if m == 0xDA {
                    // Entropy-coded data: up to a marker that is not a stuffed byte or RST.
                    loop {
                        if b.len() < i + 2 {
                            return Ok(None);
                        }
                        if b[i] == 0xFF && !(b[i + 1] == 0x00 || (0xD0..=0xD7).contains(&b[i + 1]))
                        {
                            break;
                        }
                        i += 1;
                    }
                }
            }
        }
        if i > MAX_IMAGE {
            return Err(1);
        }
    }
}

fn starts_image(b: &[u8]) -> bool {
    b.starts_with(&PNG_SIG) || b.starts_with(&[0xFF, 0xD8, 0xFF])
}

/// An image starts here, or the bytes left are the beginning of a signature.
fn could_start(rest: &[u8]) -> bool {
    starts_image(rest)
        || (rest.len() < PNG_SIG.len() && PNG_SIG.starts_with(rest))
        || (rest.len() < 3 && [0xFF, 0xD8, 0xFF].starts_with(rest))
}

impl Splitter {
    pub fn new() -> Self {
        Self::default()
    }

    /// Append bytes read from the stream.
    pub fn push(&mut self, bytes: &[u8]) {
        self.buf.extend_from_slice(bytes);
    }

    /// Bytes held, waiting for the rest of an image.
    pub fn pending(&self) -> usize {
        self.buf.len()
    }

    /// The next complete piece, if the bytes so far hold one.
    pub fn next_piece(&mut self) -> Option<Piece> {
        // Garbage before the next image start.
        let start = (0..self.buf.len()).find(|&i| could_start(&self.buf[i..]));
        match start {
            Some(0) => {}
            Some(n) => return Some(Piece::Garbage(self.take(n).len())),
            None if self.buf.is_empty() => return None,
            None => return Some(Piece::Garbage(self.take(self.buf.len()).len())),
        }
        if !starts_image(&self.buf) {
            return None; // a partial signature: wait for more
        }
        let scan = if self.buf.starts_with(&PNG_SIG) {
            scan_png(&self.buf)
        } else {
            scan_jpeg(&self.buf)
        };
        match scan {
            Ok(Some(len)) => Some(Piece::Image(self.take(len))),
            Ok(None) if self.buf.len() > MAX_IMAGE => {
                Some(Piece::Garbage(self.take(self.buf.len()).len()))
            }
            Ok(None) => None,
            Err(skip) => Some(Piece::Garbage(self.take(skip).len())),
        }
    }

    /// The stream ended: whatever is left is a cut image or garbage.
    pub fn finish(&mut self) -> Option<Piece> {
        let n = self.buf.len();
        self.buf.clear();
        (n > 0).then_some(Piece::Garbage(n))
    }

    fn take(&mut self, n: usize) -> Vec<u8> {
        let rest = self.buf.split_off(n);
        std::mem::replace(&mut self.buf, rest)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn encode(img: &image::RgbImage, fmt: image::ImageFormat) -> Vec<u8> {
        let mut c = std::io::Cursor::new(Vec::new());
        img.write_to(&mut c, fmt).unwrap();
        c.into_inner()
    }

    fn frame(k: u8) -> image::RgbImage {
        image::RgbImage::from_fn(32, 18, |x, y| {
            image::Rgb([k, (x * 7) as u8, (y * 13) as u8])
        })
    }

    fn all(s: &mut Splitter) -> Vec<Piece> {
        std::iter::from_fn(|| s.next_piece()).collect()
    }

    #[test]
    fn concatenated_pngs_and_jpegs_split_whole_even_byte_by_byte() {
        let imgs = [
            encode(&frame(10), image::ImageFormat::Png),
            encode(&frame(20), image::ImageFormat::Jpeg),
            encode(&frame(30), image::ImageFormat::Png),
        ];
        let stream: Vec<u8> = imgs.concat();
        for chunk in [1, 7, 4096] {
            let mut s = Splitter::new();
            let mut got = Vec::new();
            for c in stream.chunks(chunk) {
                s.push(c);
                got.extend(all(&mut s));
            }
            assert_eq!(s.finish(), None);
            let want: Vec<Piece> = imgs.iter().cloned().map(Piece::Image).collect();
            assert_eq!(got, want, "chunk {chunk}");
        }
    }

    #[test]
    fn garbage_is_skipped_and_a_cut_image_is_reported_at_the_end() {
        let png = encode(&frame(1), image::ImageFormat::Png);
        let mut s = Splitter::new();
        s.push(b"hello, not an image");
        s.push(&png);
        s.push(&png[..png.len() / 2]);
        let got = all(&mut s);
        assert_eq!(got, vec![Piece::Garbage(19), Piece::Image(png.clone())]);
        assert_eq!(s.finish(), Some(Piece::Garbage(png.len() / 2)));
        // A corrupt JPEG (no marker where one must be) is dropped, then the next image found.
        let mut s = Splitter::new();
        s.push(&[0xFF, 0xD8, 0xFF, 0xE0, 0x00, 0x04, 0x00, 0x00, 0x12, 0x34]);
        s.push(&png);
        let got = all(&mut s);
        assert!(
            matches!(got.last(), Some(Piece::Image(p)) if *p == png),
            "{got:?}"
        );
        assert!(
            got[..got.len() - 1]
                .iter()
                .all(|p| matches!(p, Piece::Garbage(_)))
        );
    }
}
