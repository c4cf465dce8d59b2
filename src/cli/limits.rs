//! Memory limits: the CLI estimates what a run will allocate before it
//! allocates, and refuses with the estimate in the message when it exceeds
//! the cap (`--max-memory`, by default the memory the machine has
//! available), instead of failing in the allocator half way through.
//!
//! The estimates are upper bounds on the large allocations only (images,
//! photon tuples, hierarchies); everything else is small beside them.

use crate::error::{Error, Result};
use crate::scene::{ChainType, Scene};

/// Bytes per triangle of the scene, its BVH and its 4-wide tree (positions,
/// normals, material, ids, nodes; measured sizes rounded up).
const BYTES_PER_TRIANGLE: u64 = 512;

/// Parses a memory size: a number of bytes with an optional binary suffix
/// `K`, `M`, `G` or `T` (`KiB`, `MiB`, ... and `KB`, `MB`, ... mean the same).
pub fn parse_memory(s: &str) -> std::result::Result<u64, String> {
    let t = s.trim();
    let digits = t
        .find(|c: char| !(c.is_ascii_digit() || c == '.'))
        .unwrap_or(t.len());
    let (num, unit) = t.split_at(digits);
    let value: f64 = num
        .parse()
        .map_err(|_| format!("memory size '{s}' is not a number with K, M, G or T"))?;
    let shift = match unit.trim().to_ascii_uppercase().as_str() {
        "" | "B" => 0,
        "K" | "KB" | "KIB" => 10,
        "M" | "MB" | "MIB" => 20,
        "G" | "GB" | "GIB" => 30,
        "T" | "TB" | "TIB" => 40,
        _ => return Err(format!("memory size '{s}': unknown unit '{unit}'")),
    };
    let bytes = value * (1u64 << shift) as f64;
    if !(bytes.is_finite() && bytes >= 1.0 && bytes < 2f64.powi(63)) {
        return Err(format!("memory size '{s}' is out of range"));
    }
    Ok(bytes as u64)
}

/// The memory available to new allocations: `MemAvailable` of
/// `/proc/meminfo`, or `None` where there is no such file.
pub fn available_memory() -> Option<u64> {
    let info = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = info.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

/// What a run will hold at once, in bytes, by part.
#[derive(Clone, Debug, Default)]
pub struct Estimate {
    /// `(what, bytes)` for each large allocation.
    pub parts: Vec<(String, u64)>,
}

impl Estimate {
    /// Adds a part.
    pub fn add(&mut self, what: impl Into<String>, bytes: u64) -> &mut Self {
        self.parts.push((what.into(), bytes));
        self
    }

    /// The sum of the parts.
    pub fn total(&self) -> u64 {
        self.parts.iter().map(|p| p.1).fold(0, u64::saturating_add)
    }

    /// Fails when the total exceeds `cap` (the available memory when
    /// `None`; no check where that is unknown), naming the largest part.
    pub fn check(&self, cap: Option<u64>) -> Result<()> {
        let Some(cap) = cap.or_else(available_memory) else {
            return Ok(());
        };
        let total = self.total();
        if total <= cap {
            return Ok(());
        }
        let detail: Vec<String> = self
            .parts
            .iter()
            .filter(|p| p.1 > 0)
            .map(|(w, b)| format!("{w} {}", human(*b)))
            .collect();
        Err(Error::Invalid(format!(
            "this run needs about {} of memory ({}), more than the limit of {}; \
             lower the photon count, the resolution or the chains, or raise --max-memory",
            human(total),
            detail.join(", "),
            human(cap)
        )))
    }
}

/// `bytes` with a binary unit, e.g. `1.5 GiB`.
pub fn human(bytes: u64) -> String {
    let units = ["B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"];
    let mut v = bytes as f64;
    let mut u = 0;
    while v >= 1024.0 && u + 1 < units.len() {
        v /= 1024.0;
        u += 1;
    }
    if u == 0 {
        format!("{bytes} B")
    } else {
        format!("{v:.1} {}", units[u])
    }
}

/// The scene and its hierarchies.
pub fn scene_bytes(scene: &Scene) -> u64 {
    scene.triangles.len() as u64 * BYTES_PER_TRIANGLE
}

/// Images of `w` x `h`: `films` f64 RGB films (24 bytes a pixel) plus the
/// f32 copy written out.
pub fn image_bytes(w: u32, h: u32, films: u64) -> u64 {
    w as u64 * h as u64 * (24 * films + 12)
}

/// Photon tuples: the chains of a family are traced together
/// ([`crate::tuples::photons::families`]) and a photon lands after one of
/// them at most, so at most every photon emitted for a family is stored,
/// `12 + 8k` bytes for the family's longest chain of `k` vertices
/// (`tuples::photons`), plus its grid cell entry (4 bytes), per light.
pub fn photon_bytes(photons: u64, lights: usize, chains: &[ChainType]) -> u64 {
    crate::tuples::photons::families(chains)
        .iter()
        .map(|f| {
            let k = f.iter().map(|&c| chains[c].len()).max().unwrap_or(0) as u64;
            photons.saturating_mul(16 + 8 * k)
        })
        .fold(0u64, u64::saturating_add)
        .saturating_mul(lights as u64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_sizes_with_binary_units() {
        assert_eq!(parse_memory("512").unwrap(), 512);
        assert_eq!(parse_memory("4K").unwrap(), 4096);
        assert_eq!(parse_memory("1.5G").unwrap(), 3 << 29);
        assert_eq!(parse_memory("2 GiB").unwrap(), 2 << 30);
        assert_eq!(parse_memory("1t").unwrap(), 1 << 40);
        for bad in ["", "G", "-1G", "1X", "nan", "0", "1e30T"] {
            assert!(parse_memory(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn refuses_past_the_cap_and_names_the_parts() {
        let mut e = Estimate::default();
        e.add("photon tuples", 3 << 30).add("images", 1 << 20);
        assert!(e.check(Some(4 << 30)).is_ok());
        let msg = e.check(Some(1 << 30)).unwrap_err().to_string();
        assert!(msg.contains("3.0 GiB"), "{msg}");
        assert!(msg.contains("photon tuples"), "{msg}");
        assert!(msg.contains("1.0 GiB"), "{msg}");
    }

    #[test]
    fn photon_memory_grows_with_chain_length() {
        let tt: ChainType = "TT".parse().unwrap();
        let t30: ChainType = "T^30".parse().unwrap();
        assert_eq!(
            photon_bytes(1 << 20, 1, std::slice::from_ref(&tt)),
            32 << 20
        );
        // (One family: a photon lands after one of them.)
        assert_eq!(
            photon_bytes(1 << 20, 2, &[tt.clone(), t30]),
            2 * (256 << 20)
        );
        let rt: ChainType = "RT".parse().unwrap();
        assert_eq!(photon_bytes(1 << 20, 1, &[rt, tt]), 2 * (32 << 20));
        assert_eq!(photon_bytes(u64::MAX, 4, &["T".parse().unwrap()]), u64::MAX);
    }
}
