//! Chain types: strings over R (reflection) and T (refraction) naming the
//! specular vertices between a light and a diffuse point, light side first.

use std::fmt;
use std::str::FromStr;

/// One specular interaction.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Interaction {
    /// Reflection (law of reflection with the shading normal).
    #[serde(rename = "R")]
    Reflect,
    /// Refraction (Snell's law with the shading normal).
    #[serde(rename = "T")]
    Refract,
}

/// A chain type such as `TT`, `R`, `RT` or `T^30`, light side first.
#[derive(Clone, Debug, Default, PartialEq, Eq, Hash)]
pub struct ChainType(pub Vec<Interaction>);

impl ChainType {
    /// The number of specular vertices.
    pub fn len(&self) -> usize {
        self.0.len()
    }

    /// True for the empty chain (direct lighting).
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
}

impl fmt::Display for ChainType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for i in &self.0 {
            f.write_str(match i {
                Interaction::Reflect => "R",
                Interaction::Refract => "T",
            })?;
        }
        Ok(())
    }
}

/// Every chain type of 1 to `k` specular vertices over the interactions
/// the materials allow (`reflect`: some specular material; `refract`: some
/// dielectric), shortest first, `R` before `T` at each position. A scene
/// with both gives `2^(k+1) - 2` chains.
pub fn all_chains(k: usize, reflect: bool, refract: bool) -> Vec<ChainType> {
    let letters: Vec<Interaction> = [
        (reflect, Interaction::Reflect),
        (refract, Interaction::Refract),
    ]
    .into_iter()
    .filter_map(|(on, i)| on.then_some(i))
    .collect();
    let mut out = Vec::new();
    let mut level = vec![ChainType::default()];
    for _ in 0..k {
        level = level
            .iter()
            .flat_map(|c| {
                letters.iter().map(move |&i| {
                    let mut v = c.0.clone();
                    v.push(i);
                    ChainType(v)
                })
            })
            .collect();
        out.extend(level.iter().cloned());
    }
    out
}

/// Every chain of 1..=k vertices that `materials` allow ([`all_chains`]:
/// reflections where one reflects, refractions where one refracts).
pub fn chains_up_to(k: usize, materials: &[crate::scene::Material]) -> Vec<ChainType> {
    let reflect = materials.iter().any(|m| m.can_reflect());
    let refract = materials.iter().any(|m| m.can_refract());
    all_chains(k, reflect, refract)
}

/// Longest chain accepted anywhere (the talk's longest experiment is 30).
pub const MAX_CHAIN_LEN: usize = 64;

impl FromStr for ChainType {
    type Err = String;

    /// Parses `TT`, `RT`, and powers such as `T^30` or `(RT)^2` is not
    /// supported: a power applies to the single letter before it.
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || format!("invalid chain type '{s}': expected letters R and T, e.g. TT or T^30");
        let mut out = Vec::new();
        let mut chars = s.trim().chars().peekable();
        if s.trim().is_empty() {
            return Err(bad());
        }
        while let Some(c) = chars.next() {
            let i = match c {
                'R' | 'r' => Interaction::Reflect,
                'T' | 't' => Interaction::Refract,
                _ => return Err(bad()),
            };
            if chars.peek() == Some(&'^') {
                chars.next();
                let mut digits = String::new();
                while let Some(d) = chars.peek().filter(|d| d.is_ascii_digit()) {
                    digits.push(*d);
                    chars.next();
                }
                let n: usize = digits.parse().map_err(|_| bad())?;
                if n == 0 || n > MAX_CHAIN_LEN {
                    return Err(bad());
                }
                out.extend(std::iter::repeat_n(i, n));
            } else {
                out.push(i);
            }
            if out.len() > MAX_CHAIN_LEN {
                return Err(format!(
                    "chain type '{s}' is longer than {MAX_CHAIN_LEN} vertices"
                ));
            }
        }
        Ok(ChainType(out))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_chains() {
        assert_eq!("TT".parse::<ChainType>().unwrap().to_string(), "TT");
        assert_eq!("RT".parse::<ChainType>().unwrap().len(), 2);
        assert_eq!("T^30".parse::<ChainType>().unwrap().len(), 30);
        assert_eq!("RT^3".parse::<ChainType>().unwrap().to_string(), "RTTT");
        assert!("TX".parse::<ChainType>().is_err());
        assert!("".parse::<ChainType>().is_err());
        assert!("T^0".parse::<ChainType>().is_err());
        assert!("T^65".parse::<ChainType>().is_err());
    }

    #[test]
    fn enumerates_all_chains_the_materials_allow() {
        let names = |cs: Vec<ChainType>| cs.iter().map(|c| c.to_string()).collect::<Vec<_>>();
        assert_eq!(
            names(all_chains(2, true, true)),
            ["R", "T", "RR", "RT", "TR", "TT"]
        );
        assert_eq!(names(all_chains(3, true, false)), ["R", "RR", "RRR"]);
        assert_eq!(all_chains(5, true, true).len(), (1 << 6) - 2);
        assert!(all_chains(3, false, false).is_empty());
        // Distinct, and each of its own length.
        let all = all_chains(4, true, true);
        let set: std::collections::HashSet<_> = all.iter().collect();
        assert_eq!(set.len(), all.len());
    }
}
