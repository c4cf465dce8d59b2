//! Materials: a closed set, dispatched by `match`.

use crate::math::{Float, Rgb};

use super::texture::Texture;

/// Index into [`crate::scene::Scene::materials`].
pub type MaterialId = u32;

/// The material of a surface.
#[derive(Clone, Debug, PartialEq)]
pub enum Material {
    /// Lambertian: BRDF `albedo(uv) / pi` per unit projected solid angle.
    Diffuse {
        /// Reflectance in [0, 1] per channel, over the surface's UV.
        albedo: Texture,
        /// Whether the back (the side the geometric normal points away
        /// from) reflects too; one-sided, it is black and absorbs, as
        /// Mitsuba's `diffuse` without `twosided` is.
        two_sided: bool,
    },
    /// A smooth conductor with complex index of refraction `eta + i k` per
    /// channel (relative to the exterior, assumed to be vacuum/air).
    Conductor {
        /// Real part of the index.
        eta: Rgb,
        /// Imaginary part (extinction coefficient).
        k: Rgb,
        /// A factor of the reflectance per channel (Mitsuba's
        /// `specular_reflectance`; physically one).
        tint: Rgb,
        /// Whether the back (the side the geometric normal points away
        /// from) reflects too; one-sided, it is black and absorbs, as
        /// Mitsuba's `conductor` without `twosided` is.
        two_sided: bool,
    },
    /// A smooth dielectric interface. The side the geometric normal points
    /// to is outside (index `ext_ior`), the other side inside (`int_ior`).
    Dielectric {
        /// Index of refraction inside.
        int_ior: Float,
        /// Index of refraction outside.
        ext_ior: Float,
        /// Factors of the reflected and the refracted flux per channel
        /// (Mitsuba's `specular_reflectance` and `specular_transmittance`;
        /// physically one). A branch is still picked by its Fresnel share.
        tint: [Rgb; 2],
    },
    /// A perfect mirror: reflectance 1 (on the front alone unless
    /// `two_sided`, as [`Material::Conductor`]).
    Mirror {
        /// Whether the back reflects too.
        two_sided: bool,
    },
    /// A rough conductor (Mitsuba 3's `roughconductor`): the microfacet
    /// BRDF `F(w_o.h) D(h) G / (4 |w_o.n| |w_i.n|)` times the tint
    /// ([`crate::transport::glossy`]).
    RoughConductor {
        /// Real part of the index.
        eta: Rgb,
        /// Imaginary part (extinction coefficient).
        k: Rgb,
        /// A factor of the reflectance per channel.
        tint: Rgb,
        /// Whether the back reflects too.
        two_sided: bool,
        /// The microfacet distribution.
        roughness: Roughness,
    },
    /// A rough dielectric interface (Mitsuba 3's `roughdielectric`): Walter
    /// et al.'s (2007) microfacet BSDF of reflection and refraction.
    RoughDielectric {
        /// Index of refraction inside.
        int_ior: Float,
        /// Index of refraction outside (the geometric normal's side).
        ext_ior: Float,
        /// Factors of the reflected and the refracted flux per channel.
        tint: [Rgb; 2],
        /// The microfacet distribution.
        roughness: Roughness,
    },
    /// A diffuse base under a dielectric coating (Mitsuba 3's `plastic`,
    /// smooth, and `roughplastic`): the coating reflects specularly (a
    /// delta lobe, smooth) or by its microfacets (rough), and the base
    /// reflects what the coating lets through twice.
    Plastic {
        /// The base's reflectance (`diffuse_reflectance`).
        diffuse: Texture,
        /// Index of refraction of the coating.
        int_ior: Float,
        /// Index of refraction outside.
        ext_ior: Float,
        /// A factor of the coating's reflection (`specular_reflectance`).
        tint: Rgb,
        /// Mitsuba's `nonlinear`: the base's colour shifted by the light
        /// reflected inside the coating.
        nonlinear: bool,
        /// Whether the back reflects too (`twosided`).
        two_sided: bool,
        /// The coating's roughness; `None` for a smooth coating.
        roughness: Option<Roughness>,
        /// The coating's transmittance and internal reflectance.
        coat: Coat,
    },
}

/// A microfacet normal distribution (Mitsuba 3's `distribution`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Distribution {
    /// Beckmann's, from Gaussian random surfaces (Mitsuba's default).
    Beckmann,
    /// GGX (Trowbridge-Reitz), with longer tails.
    Ggx,
}

/// The roughness of a microfacet surface (Mitsuba 3's `distribution`,
/// `alpha` or `alpha_u`/`alpha_v`, `sample_visible`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Roughness {
    /// The distribution of normals.
    pub distribution: Distribution,
    /// Roughness along the surface's first tangent (`dp/du`).
    pub alpha_u: Float,
    /// Roughness along the second tangent.
    pub alpha_v: Float,
    /// Whether the visible normals are sampled (GGX; the expectation is
    /// the same either way).
    pub sample_visible: bool,
}

impl Distribution {
    /// Every distribution.
    pub const ALL: [Distribution; 2] = [Distribution::Beckmann, Distribution::Ggx];

    /// Mitsuba's name of it (`distribution`).
    pub fn name(self) -> &'static str {
        match self {
            Distribution::Beckmann => "beckmann",
            Distribution::Ggx => "ggx",
        }
    }
}

impl Roughness {
    /// An isotropic roughness `alpha` of `distribution`, visible normals
    /// sampled (Mitsuba's defaults).
    pub fn isotropic(distribution: Distribution, alpha: Float) -> Self {
        Roughness {
            distribution,
            alpha_u: alpha,
            alpha_v: alpha,
            sample_visible: true,
        }
    }
}

/// What a plastic's coating lets through, precomputed from its index and
/// roughness as Mitsuba 3 precomputes it.
#[derive(Clone, Debug, PartialEq)]
pub struct Coat {
    /// The coating's transmittance from outside at `cos = i / (n - 1)`
    /// (empty for a smooth coating, whose is `1 - F(cos)`).
    pub transmittance: Vec<Float>,
    /// The coating's reflectance of the light the base sends up, averaged
    /// over the cosine-weighted hemisphere (`F_dr` of the inside).
    pub internal: Float,
}

impl Material {
    /// True for materials that end a specular chain (diffuse receivers).
    pub fn is_diffuse(&self) -> bool {
        matches!(self, Material::Diffuse { .. })
    }

    /// A two-sided perfect mirror.
    pub const MIRROR: Material = Material::Mirror { two_sided: true };

    /// True for materials with a non-delta lobe other than the Lambertian
    /// one (rough conductors and dielectrics, plastics): the camera's
    /// paths sample and connect them ([`crate::transport::glossy`]); no
    /// deterministic chain ends or passes through their non-delta lobe.
    pub fn is_glossy(&self) -> bool {
        matches!(
            self,
            Material::RoughConductor { .. }
                | Material::RoughDielectric { .. }
                | Material::Plastic { .. }
        )
    }

    /// A plastic (smooth with `roughness` `None`) with Mitsuba's coating
    /// tables computed.
    pub fn plastic(
        diffuse: Texture,
        (int_ior, ext_ior): (Float, Float),
        tint: Rgb,
        nonlinear: bool,
        two_sided: bool,
        roughness: Option<Roughness>,
    ) -> Material {
        let coat = crate::transport::glossy::coat(int_ior / ext_ior, roughness.as_ref());
        Material::Plastic {
            diffuse,
            int_ior,
            ext_ior,
            tint,
            nonlinear,
            two_sided,
            roughness,
            coat,
        }
    }

    /// True for a conductor or mirror that reflects on its front alone, at
    /// a path arriving on its back (`front` false): there it absorbs.
    pub fn absorbs_behind(&self, front: bool) -> bool {
        !front
            && matches!(
                self,
                Material::Conductor {
                    two_sided: false,
                    ..
                } | Material::Mirror { two_sided: false }
                    | Material::RoughConductor {
                        two_sided: false,
                        ..
                    }
                    | Material::Plastic {
                        two_sided: false,
                        ..
                    }
            )
    }

    /// This conductor made rough: a `RoughConductor` of its `eta`, `k`,
    /// tint and sides (a perfect mirror, or any other material: reflectance
    /// one, one-sided).
    pub fn roughened(self, roughness: Roughness) -> Material {
        let (eta, k, tint, two_sided) = match self {
            Material::Conductor {
                eta,
                k,
                tint,
                two_sided,
            } => (eta, k, tint, two_sided),
            _ => (Rgb::ZERO, Rgb::ONE, Rgb::ONE, false),
        };
        Material::RoughConductor {
            eta,
            k,
            tint,
            two_sided,
            roughness,
        }
    }

    /// A constant diffuse material (two-sided).
    pub fn diffuse(albedo: Rgb) -> Material {
        Material::Diffuse {
            albedo: Texture::Constant(albedo),
            two_sided: true,
        }
    }

    /// The reflectance of a diffuse material at surface coordinates `uv`
    /// seen from the `front` (the geometric normal's side) or the back:
    /// black on the back of a one-sided one; `None` for a specular material.
    pub fn diffuse_albedo(&self, front: bool, uv: [Float; 2]) -> Option<Rgb> {
        self.diffuse_texture(front).map(|t| t.eval(uv))
    }

    /// [`diffuse_albedo`](Self::diffuse_albedo)'s mean over the texture
    /// (the constant itself where it is one).
    pub fn mean_albedo(&self, front: bool) -> Option<Rgb> {
        self.diffuse_texture(front).map(Texture::mean)
    }

    /// The reflectance texture seen from the `front` or the back (a black
    /// constant on the back of a one-sided one); `None` for a specular
    /// material.
    pub fn diffuse_texture(&self, front: bool) -> Option<&Texture> {
        const BLACK: Texture = Texture::Constant(Rgb::ZERO);
        match self {
            Material::Diffuse { albedo, two_sided } => {
                Some(if *two_sided || front { albedo } else { &BLACK })
            }
            _ => None,
        }
    }

    /// True for a diffuse material whose reflectance varies over the surface.
    pub fn is_textured(&self) -> bool {
        matches!(self, Material::Diffuse { albedo, .. } if albedo.varies())
    }

    /// True for materials that can hold a specular (delta) vertex: smooth
    /// conductors, mirrors, dielectrics, and a smooth plastic's coating.
    pub fn is_specular(&self) -> bool {
        match self {
            Material::Conductor { .. } | Material::Dielectric { .. } | Material::Mirror { .. } => {
                true
            }
            Material::Plastic { roughness, .. } => roughness.is_none(),
            _ => false,
        }
    }

    /// True for a surface whose light is all specular or glossy, with no
    /// diffuse base: smooth and rough conductors and dielectrics, mirrors
    /// (what [`crate::render::guide`] aims diffuse bounces at).
    pub fn is_specular_surface(&self) -> bool {
        !matches!(self, Material::Diffuse { .. } | Material::Plastic { .. })
    }

    /// True when the material can reflect specularly (R).
    pub fn can_reflect(&self) -> bool {
        self.is_specular()
    }

    /// True when the material can refract (T).
    pub fn can_refract(&self) -> bool {
        matches!(self, Material::Dielectric { .. })
    }

    /// A short human-readable description (for `pathcuts info`).
    pub fn describe(&self) -> String {
        match self {
            Material::Diffuse { albedo, .. } => {
                let m = albedo.mean();
                let what = match albedo {
                    Texture::Constant(_) => "albedo",
                    Texture::Checkerboard { .. } => "checkerboard albedo of mean",
                    Texture::Bitmap { .. } => "bitmap albedo of mean",
                };
                format!(
                    "diffuse {what} ({:.3}, {:.3}, {:.3})",
                    m.0[0], m.0[1], m.0[2]
                )
            }
            Material::Conductor { eta, k, .. } => format!(
                "conductor eta ({:.3}, {:.3}, {:.3}) k ({:.3}, {:.3}, {:.3})",
                eta.0[0], eta.0[1], eta.0[2], k.0[0], k.0[1], k.0[2]
            ),
            Material::Dielectric {
                int_ior, ext_ior, ..
            } => {
                format!("dielectric int_ior {int_ior} ext_ior {ext_ior}")
            }
            Material::Mirror { .. } => "mirror".to_string(),
            Material::RoughConductor {
                eta, k, roughness, ..
            } => format!(
                "rough conductor eta ({:.3}, {:.3}, {:.3}) k ({:.3}, {:.3}, {:.3}) {}",
                eta.0[0],
                eta.0[1],
                eta.0[2],
                k.0[0],
                k.0[1],
                k.0[2],
                describe_roughness(roughness)
            ),
            Material::RoughDielectric {
                int_ior,
                ext_ior,
                roughness,
                ..
            } => format!(
                "rough dielectric int_ior {int_ior} ext_ior {ext_ior} {}",
                describe_roughness(roughness)
            ),
            Material::Plastic {
                diffuse,
                int_ior,
                roughness,
                ..
            } => {
                let m = diffuse.mean();
                let coat = roughness
                    .as_ref()
                    .map_or("smooth".to_string(), describe_roughness);
                format!(
                    "plastic int_ior {int_ior}, {coat} coating, diffuse mean ({:.3}, {:.3}, {:.3})",
                    m.0[0], m.0[1], m.0[2]
                )
            }
        }
    }
}

/// `distribution alpha_u [x alpha_v]`.
fn describe_roughness(r: &Roughness) -> String {
    let d = r.distribution.name();
    if r.alpha_u == r.alpha_v {
        format!("{d} alpha {}", r.alpha_u)
    } else {
        format!("{d} alpha {} x {}", r.alpha_u, r.alpha_v)
    }
}

/// Named metals: `(eta, k)` in linear RGB.
///
/// Source: the measured spectra of Mitsuba 0.6's `data/ior/*.spd` (from
/// Palik, *Handbook of Optical Constants of Solids*), integrated against the
/// sRGB colour matching functions, as tabulated in the Tungsten renderer's
/// `ComplexIorData.hpp`.
pub fn named_conductor(name: &str) -> Option<(Rgb, Rgb)> {
    let v = match name {
        "Au" => (
            Rgb::new(0.143_119, 0.374_957, 1.442_48),
            Rgb::new(3.983_16, 2.385_72, 1.603_22),
        ),
        "Ag" => (
            Rgb::new(0.155_265, 0.116_723, 0.138_342),
            Rgb::new(4.828_35, 3.122_25, 2.146_96),
        ),
        "Cu" => (
            Rgb::new(0.200_438, 0.924_033, 1.102_21),
            Rgb::new(3.912_95, 2.452_85, 2.142_19),
        ),
        "Al" => (
            Rgb::new(1.657_46, 0.880_369, 0.521_229),
            Rgb::new(9.223_87, 6.269_52, 4.837),
        ),
        _ => return None,
    };
    Some(v)
}

/// Names accepted by [`named_conductor`].
pub const CONDUCTOR_NAMES: &[&str] = &["Au", "Ag", "Cu", "Al"];
