//! A render split into parts for a farm: part `i` of `n` does the work
//! units whose index is `i` modulo `n` (the gather's tiles, the splat's
//! root triangles, the light tracer's batches), and the parts' exact sums
//! ([`super::exact`]) add up to the image one process makes, bit for bit.
//!
//! Units are dealt round-robin, not in runs, so that a part's share of a
//! bright region (a caustic's tiles, a lens' roots) is its share of the
//! whole. Every part repeats the deterministic setup (the census, the
//! camera probes, the gather's photon tuples): nothing passes between
//! them but their files.

use std::fmt;
use std::path::Path;
use std::str::FromStr;

use crate::error::Error;

type Result<T> = std::result::Result<T, Error>;
use crate::math::Float;
use crate::scene::Scene;

use super::exact::ExactFilm;
use super::film::Film;
use super::output::{self, ImageInfo};

/// One of `count` disjoint shares of a render's work.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Part {
    /// This share's index, `0..count`.
    pub index: u32,
    /// How many shares the work is dealt into (at least 1).
    pub count: u32,
}

impl Part {
    /// All the work: one part of one.
    pub const WHOLE: Part = Part { index: 0, count: 1 };

    /// Part `index` of `count`, or why not.
    pub fn new(index: u32, count: u32) -> std::result::Result<Part, String> {
        if count == 0 {
            return Err("a render has at least 1 part".into());
        }
        if index >= count {
            return Err(format!(
                "part {index} of {count} does not exist: parts are numbered 0 to {}",
                count - 1
            ));
        }
        Ok(Part { index, count })
    }

    /// True when this part does work unit `unit`.
    #[inline]
    pub fn owns(&self, unit: u64) -> bool {
        unit % u64::from(self.count) == u64::from(self.index)
    }

    /// True for the whole render.
    pub fn is_whole(&self) -> bool {
        self.count == 1
    }

    /// How many of units `0..n` this part does.
    pub fn share_of(&self, n: u64) -> u64 {
        let (c, i) = (u64::from(self.count), u64::from(self.index));
        n / c + u64::from(n % c > i)
    }

    /// The `j`-th unit this part does, in increasing order.
    #[inline]
    pub fn unit(&self, j: u64) -> u64 {
        u64::from(self.index) + j * u64::from(self.count)
    }
}

impl Default for Part {
    fn default() -> Self {
        Part::WHOLE
    }
}

impl fmt::Display for Part {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl FromStr for Part {
    type Err = String;

    /// `i/n`, 0-based (a Kubernetes `JOB_COMPLETION_INDEX` or a Slurm
    /// `SLURM_ARRAY_TASK_ID` of an array `0-(n-1)`).
    fn from_str(s: &str) -> std::result::Result<Part, String> {
        let bad =
            || format!("'{s}' is not a part: write i/n, e.g. 0/4 (parts are numbered from 0)");
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let i = i.trim().parse::<u32>().map_err(|_| bad())?;
        let n = n.trim().parse::<u32>().map_err(|_| bad())?;
        Part::new(i, n)
    }
}

/// The EXR attribute naming a part file's part, `i/n`.
pub const PART_ATTRIBUTE: &str = "pathcuts.part";
/// The EXR attribute of a part file's render fingerprint ([`fingerprint`]).
pub const FINGERPRINT_ATTRIBUTE: &str = "pathcuts.fingerprint";
/// The EXR attribute of the binary exponent of a part file's unit.
pub const EXPONENT_ATTRIBUTE: &str = "pathcuts.exponent";

/// The 32-bit words of each channel's `i128` sum, low word first, as the
/// part file's `exact.C.k` channels.
const WORDS: usize = 4;
const CHANNELS: [&str; 3] = ["R", "G", "B"];

/// A 64-bit FNV-1a hash: stable across builds and machines (unlike the
/// standard library's hasher), for a render's fingerprint.
#[derive(Clone, Copy)]
struct Fnv(u64);

impl Fnv {
    fn new() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
    fn bytes(&mut self, b: &[u8]) {
        for &x in b {
            self.0 = (self.0 ^ u64::from(x)).wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    fn float(&mut self, x: Float) {
        self.bytes(&x.to_bits().to_le_bytes());
    }
}

impl fmt::Write for Fnv {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        self.bytes(s.as_bytes());
        Ok(())
    }
}

/// What must agree between the parts of one render: the scene (every
/// triangle's vertices and normals, its materials, lights and camera) and
/// the resolved render settings `spec` (JSON, [`super::spec`]), hashed.
pub fn fingerprint(scene: &Scene, spec: &str) -> String {
    use fmt::Write as _;
    let mut h = Fnv::new();
    for t in &scene.triangles {
        for v in t.p.iter().chain(&t.n) {
            for c in v.iter() {
                h.float(*c);
            }
        }
        h.bytes(&t.material.to_le_bytes());
    }
    let _ = write!(
        h,
        "{:?}{:?}{:?}{}",
        scene.materials, scene.lights, scene.camera, spec
    );
    format!("{:016x}", h.0)
}

/// A part file read back: its part, fingerprint, exact sums and metadata.
#[derive(Clone, Debug)]
pub struct PartFile {
    /// Which part it holds.
    pub part: Part,
    /// Its render's fingerprint.
    pub fingerprint: String,
    /// Its exact sums.
    pub exact: ExactFilm,
    /// Passes and settings of its render.
    pub info: ImageInfo,
}

/// Writes part `part` of a render, the exact sums `exact`, to `path`: an
/// EXR whose `R, G, B` are the part's own image (viewable, not mergeable)
/// and whose `exact.C.k` channels (unsigned 32-bit) hold word `k` of each
/// sum, with the part, the fingerprint and the unit as attributes.
pub fn write_part(
    path: &Path,
    exact: &ExactFilm,
    info: &ImageInfo,
    part: Part,
    fingerprint: &str,
) -> Result<()> {
    use exr::meta::attribute::AttributeValue;
    use exr::prelude::*;
    let film = exact.to_film();
    let mut channels: Vec<AnyChannel<FlatSamples>> = Vec::new();
    for (c, name) in CHANNELS.iter().enumerate() {
        channels.push(AnyChannel::new(
            *name,
            FlatSamples::F32(film.pixels.iter().map(|p| p.0[c] as f32).collect()),
        ));
        for k in 0..WORDS {
            let words = exact
                .sums
                .iter()
                .map(|s| (s[c] as u128 >> (32 * k)) as u32)
                .collect();
            channels.push(AnyChannel::new(
                format!("exact.{name}.{k}").as_str(),
                FlatSamples::U32(words),
            ));
        }
    }
    let mut attrs = output::layer_attributes(info)?;
    for (key, value) in [
        (PART_ATTRIBUTE, part.to_string()),
        (FINGERPRINT_ATTRIBUTE, fingerprint.to_string()),
    ] {
        attrs.other.insert(
            Text::from(key),
            AttributeValue::Text(Text::from(value.as_str())),
        );
    }
    attrs.other.insert(
        Text::from(EXPONENT_ATTRIBUTE),
        AttributeValue::I32(exact.exponent),
    );
    let layer = Layer::new(
        (exact.width as usize, exact.height as usize),
        attrs,
        Encoding::SMALL_LOSSLESS,
        AnyChannels::sort(SmallVec::from_vec(channels)),
    );
    let image = Image::from_layer(layer);
    output::write_atomically(path, |w| {
        image.write().to_buffered(w).map_err(|e| e.to_string())
    })
}

/// Reads a part file written by [`write_part`], or says why it is not one.
pub fn read_part(path: &Path) -> Result<PartFile> {
    use exr::meta::attribute::AttributeValue;
    use exr::prelude::*;
    if !path.exists() {
        return Err(crate::error::Error::io(
            path,
            std::io::Error::new(std::io::ErrorKind::NotFound, "no such file"),
        ));
    }
    let bad = |m: String| crate::error::Error::parse(path, None, m);
    let image = read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .first_valid_layer()
        .all_attributes()
        .from_file(path)
        .map_err(|e| bad(format!("not a readable EXR image: {e}")))?;
    let layer = &image.layer_data;
    let attrs = &layer.attributes.other;
    let text = |key: &str| match attrs.get(&Text::from(key)) {
        Some(AttributeValue::Text(t)) => Some(t.to_string()),
        _ => None,
    };
    let not_part = || {
        bad(format!(
            "not a part of a render (no {PART_ATTRIBUTE} attribute): write parts with `pathcuts render --part i/n --exr FILE`"
        ))
    };
    let part: Part = text(PART_ATTRIBUTE)
        .ok_or_else(not_part)?
        .parse()
        .map_err(|e| bad(format!("its {PART_ATTRIBUTE}: {e}")))?;
    let fingerprint = text(FINGERPRINT_ATTRIBUTE).ok_or_else(not_part)?;
    let exponent = match attrs.get(&Text::from(EXPONENT_ATTRIBUTE)) {
        Some(&AttributeValue::I32(e)) => e,
        _ => return Err(not_part()),
    };
    let (w, h) = (layer.size.width(), layer.size.height());
    let mut exact = ExactFilm::new(w as u32, h as u32, exponent);
    for (c, name) in CHANNELS.iter().enumerate() {
        for k in 0..WORDS {
            let want = format!("exact.{name}.{k}");
            let ch = layer
                .channel_data
                .list
                .iter()
                .find(|ch| ch.name.to_string() == want)
                .ok_or_else(|| bad(format!("part file without its channel {want}")))?;
            let FlatSamples::U32(words) = &ch.sample_data else {
                return Err(bad(format!("channel {want} is not 32-bit unsigned")));
            };
            if words.len() != exact.sums.len() {
                return Err(bad(format!("channel {want} has the wrong size")));
            }
            for (s, word) in exact.sums.iter_mut().zip(words.iter().copied()) {
                s[c] = (s[c] as u128 | (u128::from(word) << (32 * k))) as i128;
            }
        }
    }
    let info = ImageInfo {
        comment: layer
            .attributes
            .comments
            .as_ref()
            .map(|t| t.to_string())
            .unwrap_or_default(),
        passes: match attrs.get(&Text::from("passes")) {
            Some(&AttributeValue::I32(n)) => n.max(0) as u32,
            _ => 0,
        },
        spec: text(output::SPEC_ATTRIBUTE).unwrap_or_default(),
        stop: text(output::STOP_ATTRIBUTE).unwrap_or_default(),
    };
    Ok(PartFile {
        part,
        fingerprint,
        exact,
        info,
    })
}

/// Adds the parts `files` (all `n` of one render, each once, any order)
/// into the render's image, refusing a missing, duplicated or foreign
/// part by name. Returns the image and the first part's metadata.
pub fn merge(files: &[impl AsRef<Path>]) -> Result<(Film, ImageInfo)> {
    let mut parts: Vec<(std::path::PathBuf, PartFile)> = Vec::new();
    for f in files {
        let path = f.as_ref();
        let p = read_part(path)?;
        if let Some((first, q)) = parts.first() {
            let foreign = |what: &str| {
                Err(Error::Invalid(format!(
                    "{}: not a part of the same render as {} ({what} differs)",
                    path.display(),
                    first.display()
                )))
            };
            if p.fingerprint != q.fingerprint {
                return foreign("the scene or the render settings");
            }
            if p.part.count != q.part.count {
                return foreign(&format!(
                    "the number of parts: {} against {}",
                    p.part.count, q.part.count
                ));
            }
            if (p.exact.width, p.exact.height, p.exact.exponent)
                != (q.exact.width, q.exact.height, q.exact.exponent)
            {
                return foreign("the image size or unit");
            }
        }
        if let Some((other, _)) = parts.iter().find(|(_, q)| q.part == p.part) {
            return Err(Error::Invalid(format!(
                "{}: part {} is given twice (also {})",
                path.display(),
                p.part,
                other.display()
            )));
        }
        parts.push((path.to_path_buf(), p));
    }
    let Some((_, first)) = parts.first() else {
        return Err(Error::Invalid("no parts to merge".into()));
    };
    let n = first.part.count;
    if parts.len() != n as usize {
        let missing: Vec<String> = (0..n)
            .filter(|i| parts.iter().all(|(_, p)| p.part.index != *i))
            .take(8)
            .map(|i| format!("{i}/{n}"))
            .collect();
        return Err(Error::Invalid(format!(
            "{} of {n} parts given: missing {}{}",
            parts.len(),
            missing.join(", "),
            if n as usize - parts.len() > missing.len() {
                ", ..."
            } else {
                ""
            }
        )));
    }
    let mut sum = ExactFilm::new(first.exact.width, first.exact.height, first.exact.exponent);
    for (_, p) in &parts {
        sum.merge(&p.exact);
    }
    if let Some(i) = sum.overflow {
        return Err(Error::Invalid(format!(
            "pixel {i} of the merged image leaves the range of the exact sums"
        )));
    }
    let info = first.info.clone();
    Ok((sum.to_film(), info))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parts_deal_every_unit_once() {
        for n in [1u32, 3, 7] {
            let parts: Vec<Part> = (0..n).map(|i| Part::new(i, n).unwrap()).collect();
            for unit in 0..100u64 {
                assert_eq!(parts.iter().filter(|p| p.owns(unit)).count(), 1);
            }
            for m in [0u64, 1, 5, 99] {
                let total: u64 = parts.iter().map(|p| p.share_of(m)).sum();
                assert_eq!(total, m);
                for p in &parts {
                    assert_eq!(p.share_of(m), (0..m).filter(|&u| p.owns(u)).count() as u64);
                    let owned: Vec<u64> = (0..m).filter(|&u| p.owns(u)).collect();
                    let dealt: Vec<u64> = (0..p.share_of(m)).map(|j| p.unit(j)).collect();
                    assert_eq!(dealt, owned);
                }
            }
        }
    }

    #[test]
    fn parts_parse_and_refuse() {
        assert_eq!("2/7".parse::<Part>(), Ok(Part { index: 2, count: 7 }));
        assert!(
            "7/7"
                .parse::<Part>()
                .unwrap_err()
                .contains("numbered 0 to 6")
        );
        assert!("0/0".parse::<Part>().is_err());
        assert!("1".parse::<Part>().is_err());
        assert!("a/3".parse::<Part>().is_err());
        assert_eq!(Part::new(2, 7).unwrap().to_string(), "2/7");
    }
}
