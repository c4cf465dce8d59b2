//! The splat's options and the counts of what it did.

use crate::math::Float;
use crate::render::schedule::StopPoint;

use super::TAIL_SHARE;

/// Options of the splatting pass.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct SplatOptions {
    /// A beam is splatted once its landing triangle is at most this wide
    /// on the image, in pixels.
    pub max_edge: Float,
    /// A sub-triangle whose corners all miss (or are all unseen) stays open
    /// while the camera's image of its own triangle is wider than this, in
    /// pixels: light may pass between its corners.
    pub dark_edge: Float,
    /// Split every root at least this many times.
    pub min_depth: u32,
    /// Split no root more than this many times (an upper limit; the error
    /// decides).
    pub max_depth: u32,
    /// Without a time budget, stop splitting open sub-triangles whose flux
    /// at stake is below this share of the image's mean caustic pixel.
    pub tolerance: Float,
    /// Under a budget, the share of it the tail traces for (see
    /// [`TAIL_SHARE`]).
    pub tail_share: Float,
    /// About how many cells a flat area emitter is cut into, whose beams
    /// are spread over each cell's image ([`super::blur`]); 0: none, each of its
    /// points sharp. An emitter of more triangles than this keeps its
    /// points.
    pub cells: u32,
}

impl Default for SplatOptions {
    fn default() -> Self {
        SplatOptions {
            max_edge: 0.5,
            dark_edge: 2.0,
            min_depth: 1,
            max_depth: 16,
            tolerance: TOLERANCE,
            tail_share: TAIL_SHARE,
            cells: crate::render::budget::SPLAT_CELLS,
        }
    }
}

/// The default [`SplatOptions::tolerance`], tuned on the tuning set of
/// BENCHMARKS.md (its list of constants).
pub const TOLERANCE: Float = 0.005;

/// What a splatting pass did.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct SplatStats {
    /// Root triangles (specular triangles, per light).
    pub roots: u64,
    /// Corners traced from the light.
    pub corners: u64,
    /// Rays traced for the corners and the completion photons (segments
    /// of their paths; camera visibility rays not counted).
    pub segments: u64,
    /// Camera rays probing what each pixel sees (the beams' visibility).
    pub probes: u64,
    /// Beams spread over the pixels as triangles.
    pub beams: u64,
    /// Pixels of wide beams that [`super::mask`] weighed.
    pub masked: u64,
    /// Of the beams, those the camera sees in part (blended).
    pub partial: u64,
    /// Open sub-triangles completed by seeded photons.
    pub unresolved: u64,
    /// Photons traced to complete them.
    pub points: u64,
    /// Refinement rounds.
    pub rounds: u32,
    /// Sub-triangles still open when the refinement stopped.
    pub open: u64,
    /// The refinement stopped at this threshold of flux at stake (pixel
    /// value summed over the image).
    pub threshold: Float,
    /// Under a budget, the seconds of the splat's share its rounds handed
    /// on to the camera's passes ([`super::Handoff`]; 0: none).
    pub handed_on: Float,
    /// Where the rounds handed on: the relMSE their completion was
    /// estimated to leave (the noise of its photons).
    pub handoff_noise: Float,
    /// Chains integrated by beams (the census' major chains).
    pub major_chains: Vec<String>,
    /// The share of the caustics' image the census gave the tail.
    pub tail_share: Float,
    /// Photons light-traced for the tail, per light.
    pub tail_photons: u64,
    /// Where the splat got to ([`StopPoint`]'s splat fields: tail batches,
    /// root chunks, groups, completion chunks).
    pub reached: StopPoint,
    /// Wall time, seconds.
    pub seconds: Float,
}

impl SplatStats {
    pub(super) fn add(&mut self, o: &SplatStats) {
        self.roots += o.roots;
        self.corners += o.corners;
        self.segments += o.segments;
        self.beams += o.beams;
        self.masked += o.masked;
        self.partial += o.partial;
        self.unresolved += o.unresolved;
        self.points += o.points;
    }
}
