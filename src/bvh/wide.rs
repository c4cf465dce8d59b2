//! The 4-wide traversal hierarchy, collapsed from the binary one.
//!
//! The binary SAH tree ([`Bvh::nodes`](super::Bvh::nodes)) stays the public,
//! exact view; the ray queries walk this copy instead, in which every node
//! stores the boxes of up to four children side by side (structure of
//! arrays), so one node visit tests four boxes from two cache lines and the
//! four slab tests vectorize (Wald, Benthin, Boulos 2008, "Getting Rid of
//! Packets"; Dammertz et al. 2008, "Shallow Bounding Volume Hierarchies").
//!
//! Collapse: starting from the two children of a binary interior node, the
//! interior child of largest surface area is replaced by its two children
//! until there are four or only leaves remain (ties: the leftmost), so the
//! wide tree has about a third of the binary interior nodes. The child boxes
//! are the binary nodes' outward-rounded `f32` boxes, bit for bit, and a
//! wide leaf slot is a binary leaf (at most
//! [`MAX_LEAF_SIZE`](super::MAX_LEAF_SIZE) triangles); so the enclosure
//! invariant carries over. The collapse is serial and depends only on the
//! binary tree: deterministic.

use super::Node;

/// Child slot marker of an unused slot.
pub(crate) const EMPTY: u32 = u32::MAX;

/// One node of the 4-wide tree: 128 bytes (two cache lines).
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(64))]
pub(crate) struct Wide {
    /// `b[s][i]`: for `s` = 0, 1, 2 the lower `x`, `y`, `z` and for
    /// `s` = 3, 4, 5 the upper `x`, `y`, `z` of child slot `i`. An unused
    /// slot has the empty box (lower `+inf`, upper `-inf`), which no ray meets.
    pub(crate) b: [[f32; 4]; 6],
    /// Interior child: index of its wide node; leaf child: first index into
    /// the leaf-ordered ids; unused slot: [`EMPTY`].
    pub(crate) child: [u32; 4],
    /// Leaf child: its triangle count (> 0); interior or unused slot: 0.
    pub(crate) count: [u32; 4],
}

impl Wide {
    /// A node with four unused slots.
    const UNUSED: Wide = Wide {
        b: [
            [f32::INFINITY; 4],
            [f32::INFINITY; 4],
            [f32::INFINITY; 4],
            [f32::NEG_INFINITY; 4],
            [f32::NEG_INFINITY; 4],
            [f32::NEG_INFINITY; 4],
        ],
        child: [EMPTY; 4],
        count: [0; 4],
    };
}

/// The wide tree over the binary `nodes` (root 0); empty for no nodes.
pub(crate) fn collapse(nodes: &[Node]) -> Vec<Wide> {
    let mut out = Vec::with_capacity(nodes.len() / 5 + 1);
    if !nodes.is_empty() {
        emit(nodes, 0, &mut out);
    }
    out
}

/// The `[left, right]` children of binary node `i`, `None` for a leaf.
fn binary_children(nodes: &[Node], i: usize) -> Option<[usize; 2]> {
    let n = &nodes[i];
    (!n.is_leaf()).then_some([i + 1, n.offset as usize])
}

/// Appends the wide node for binary node `bin` (and, depth first, its wide
/// descendants) to `out`; returns its index.
fn emit(nodes: &[Node], bin: usize, out: &mut Vec<Wide>) -> u32 {
    let mut slots = [0usize; 4];
    let mut len = match binary_children(nodes, bin) {
        // Only a root can be a leaf here: a wide node with one slot.
        None => {
            slots[0] = bin;
            1
        }
        Some([l, r]) => {
            slots[..2].copy_from_slice(&[l, r]);
            2
        }
    };
    while len < 4 {
        let mut pick: Option<(f64, usize, [usize; 2])> = None;
        for (s, &i) in slots[..len].iter().enumerate() {
            if let Some(lr) = binary_children(nodes, i) {
                let area = nodes[i].bounds().surface_area();
                if pick.is_none_or(|(a, _, _)| area > a) {
                    pick = Some((area, s, lr));
                }
            }
        }
        let Some((_, s, [l, r])) = pick else { break };
        slots.copy_within(s + 1..len, s + 2);
        slots[s] = l;
        slots[s + 1] = r;
        len += 1;
    }
    let me = out.len();
    out.push(Wide::UNUSED);
    for (s, &i) in slots[..len].iter().enumerate() {
        let n = &nodes[i];
        for a in 0..3 {
            out[me].b[a][s] = n.min[a];
            out[me].b[a + 3][s] = n.max[a];
        }
        if n.is_leaf() {
            out[me].child[s] = n.offset;
            out[me].count[s] = n.leaf_len() as u32;
        } else {
            let c = emit(nodes, i, out);
            out[me].child[s] = c;
        }
    }
    me as u32
}

/// The interior levels of the wide tree `w` rooted at node 0 (0 when empty).
pub(crate) fn depth(w: &[Wide]) -> u32 {
    if w.is_empty() {
        return 0;
    }
    let mut best = 0;
    let mut stack = vec![(0u32, 1u32)];
    while let Some((n, d)) = stack.pop() {
        best = best.max(d);
        let node = &w[n as usize];
        for i in 0..4 {
            if node.child[i] != EMPTY && node.count[i] == 0 {
                stack.push((node.child[i], d + 1));
            }
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bvh::Bvh;
    use crate::math::Vec3;
    use crate::scene::Triangle;

    #[test]
    fn wide_node_is_two_cache_lines() {
        assert_eq!(std::mem::size_of::<Wide>(), 128);
        assert_eq!(std::mem::align_of::<Wide>(), 64);
    }

    /// A seeded soup of small triangles.
    fn soup(n: usize) -> Vec<Triangle> {
        let mut rnd = crate::bvh::xorshift(0x2545_F491_4F6C_DD1D);
        (0..n)
            .map(|_| {
                let c = Vec3::new(rnd(), rnd(), rnd());
                let e = |r: &mut dyn FnMut() -> f64| Vec3::new(r(), r(), r()) * 0.05;
                let (a, b) = (e(&mut rnd), e(&mut rnd));
                Triangle::facing_z([c, c + a, c + b])
            })
            .collect()
    }

    /// Every binary leaf appears in exactly one wide slot, with its box bit
    /// for bit; every wide node but the root is referenced exactly once, by
    /// an earlier node; interior slots hold the box of their whole subtree.
    fn check(bvh: &Bvh) {
        let wide = &bvh.wide;
        assert_eq!(wide.is_empty(), bvh.nodes.is_empty());
        let mut leaf_seen = vec![0u32; bvh.ids.len()];
        let mut referenced = vec![0u32; wide.len()];
        for (w, node) in wide.iter().enumerate() {
            let used = node.child.iter().filter(|&&c| c != EMPTY).count();
            assert!(used >= 1 && (used >= 2 || w == 0));
            for s in 0..4 {
                let c = node.child[s];
                if c == EMPTY {
                    assert_eq!(node.count[s], 0);
                    continue;
                }
                let (lo, hi) = (
                    [0, 1, 2].map(|a| node.b[a][s]),
                    [3, 4, 5].map(|a| node.b[a][s]),
                );
                if node.count[s] > 0 {
                    let leaf = bvh
                        .nodes
                        .iter()
                        .find(|n| n.is_leaf() && n.offset == c)
                        .expect("a binary leaf");
                    assert_eq!((leaf.min, leaf.max), (lo, hi));
                    assert_eq!(leaf.leaf_len(), node.count[s] as usize);
                    for k in c..c + node.count[s] {
                        leaf_seen[k as usize] += 1;
                    }
                } else {
                    assert!(c as usize > w && (c as usize) < wide.len());
                    referenced[c as usize] += 1;
                    // The child's slots lie inside this slot's box.
                    let ch = &wide[c as usize];
                    for t in 0..4 {
                        if ch.child[t] != EMPTY {
                            for a in 0..3 {
                                assert!(lo[a] <= ch.b[a][t] && ch.b[a + 3][t] <= hi[a]);
                            }
                        }
                    }
                }
            }
        }
        assert!(leaf_seen.iter().all(|&k| k == 1));
        if !wide.is_empty() {
            assert_eq!(referenced[0], 0);
            assert!(referenced[1..].iter().all(|&k| k == 1));
        }
    }

    #[test]
    fn collapse_covers_every_leaf_once() {
        for n in [0, 1, 3, 4, 5, 17, 200, 5000] {
            let tris = soup(n);
            let bvh = Bvh::build(&tris);
            check(&bvh);
            if n > 64 {
                // Each wide node stands for two or three binary interior
                // nodes (only near the leaves fewer): at most 2/3 as many.
                let interior = bvh.nodes.len() - bvh.stats().leaves;
                assert!(
                    3 * bvh.wide.len() < 2 * interior,
                    "{} {interior}",
                    bvh.wide.len()
                );
            }
        }
    }
}
