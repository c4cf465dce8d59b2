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

/// Chain types as a trie of their prefixes, light side first: node 0 is
/// the empty prefix, and each node has a child after a reflection and
/// after a refraction where a chain goes on so. The splat's beams follow
/// every chain of a trie at once; the tail's photons follow only its
/// prefixes.
#[derive(Clone, Debug)]
pub struct ChainTrie {
    /// Per node, the node after a reflection and after a refraction.
    next: Vec<[Option<u32>; 2]>,
    /// Per node, the index of the chain its prefix is, if one.
    chain: Vec<Option<u32>>,
}

impl ChainTrie {
    /// The trie of `chains`' prefixes (a chain given twice is its last
    /// index).
    pub fn new(chains: &[ChainType]) -> Self {
        let mut t = ChainTrie {
            next: vec![[None; 2]],
            chain: vec![None],
        };
        for (ci, c) in chains.iter().enumerate() {
            let mut node = 0usize;
            for &i in &c.0 {
                let k = i as usize;
                node = match t.next[node][k] {
                    Some(n) => n as usize,
                    None => {
                        t.next.push([None; 2]);
                        t.chain.push(None);
                        let n = t.next.len() - 1;
                        t.next[node][k] = Some(n as u32);
                        n
                    }
                };
            }
            t.chain[node] = Some(ci as u32);
        }
        t
    }

    /// The node after `k` from `node`, if a chain goes on so.
    pub fn step(&self, node: u32, k: Interaction) -> Option<u32> {
        self.next[node as usize][k as usize]
    }

    /// The children of `node`: after a reflection, after a refraction.
    pub fn children(&self, node: u32) -> [Option<u32>; 2] {
        self.next[node as usize]
    }

    /// The index of the chain that `node`'s prefix is, if one.
    pub fn chain(&self, node: u32) -> Option<u32> {
        self.chain[node as usize]
    }

    /// The number of nodes, the root included.
    pub fn len(&self) -> usize {
        self.next.len()
    }

    /// Whether the trie is the root alone (no chain but the empty one).
    pub fn is_empty(&self) -> bool {
        self.next.len() == 1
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

    #[test]
    fn the_trie_shares_prefixes() {
        let chains: Vec<ChainType> = ["T", "TT", "TRT", "R"]
            .iter()
            .map(|s| s.parse().unwrap())
            .collect();
        let t = ChainTrie::new(&chains);
        // root, T, TT, TR, TRT, R
        assert_eq!(t.len(), 6);
        let tn = t.step(0, Interaction::Refract).unwrap();
        assert_eq!(t.chain(tn), Some(0));
        assert_eq!(t.chain(t.step(tn, Interaction::Refract).unwrap()), Some(1));
        let tr = t.step(tn, Interaction::Reflect).unwrap();
        assert_eq!(t.chain(tr), None);
        assert_eq!(t.chain(t.step(tr, Interaction::Refract).unwrap()), Some(2));
        assert_eq!(t.chain(t.step(0, Interaction::Reflect).unwrap()), Some(3));
        assert_eq!(
            t.step(tn, Interaction::Refract)
                .and_then(|n| t.children(n)[0]),
            None
        );
    }
}
