//! The periodic cubic box with Lees–Edwards strain (SPEC §1).
//!
//! The image of the box above (below) in `y` is shifted by `+gamma L` (`-gamma L`) in `x`.
//! Velocities are stored as *peculiar* velocities `p/m`, so an image across the `y`
//! boundary needs no velocity correction: the lab-frame relative velocity of a pair is
//! `dv_peculiar + gammadot * r_ij,y * e_x` for any image, which carries the jump
//! `gammadot * L` automatically (see [`LeBox::lab_relative_velocity`]).

use nalgebra::Vector3;

pub type Vec3 = Vector3<f64>;

/// A periodic image `(n_x, n_y, n_z)` of a pair, each in `-2..=2`, packed in one byte.
pub type Image = u8;
/// The zero image.
pub const IMAGE_ZERO: Image = 62; // (2 * 25 + 2 * 5 + 2)

#[inline(always)]
pub fn pack_image(nx: i32, ny: i32, nz: i32) -> Image {
    debug_assert!((-2..=2).contains(&nx) && (-2..=2).contains(&ny) && (-2..=2).contains(&nz));
    ((nx + 2) * 25 + (ny + 2) * 5 + (nz + 2)) as Image
}

#[inline(always)]
pub fn unpack_image(c: Image) -> (i32, i32, i32) {
    let c = c as i32;
    (c / 25 - 2, (c / 5) % 5 - 2, c % 5 - 2)
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LeBox {
    /// Box side `L`.
    pub l: f64,
    /// Current Lees–Edwards strain `gamma`.
    pub gamma: f64,
    /// Current strain rate `gammadot`.
    pub gammadot: f64,
}

impl LeBox {
    pub fn cubic(l: f64) -> Self {
        Self {
            l,
            gamma: 0.0,
            gammadot: 0.0,
        }
    }

    pub fn volume(&self) -> f64 {
        self.l * self.l * self.l
    }

    /// The `x` shift of the upper image with the strain taken relative to `gamma_ref`
    /// (an integer strain is a lattice vector, so `gamma` and `gamma - k` are the same box).
    #[inline(always)]
    pub fn shift_rel(&self, gamma_ref: f64) -> f64 {
        (self.gamma - gamma_ref) * self.l
    }

    /// Integer strain closest to the current one: a reference that keeps the shift below L/2.
    pub fn gamma_ref(&self) -> f64 {
        self.gamma.round()
    }

    /// Displacement of image `(nx, ny, nz)` of a particle, with strain measured from
    /// `gamma_ref`: `(nx L + ny (gamma - gamma_ref) L, ny L, nz L)`.
    #[inline(always)]
    pub fn image_offset(&self, img: Image, gamma_ref: f64) -> Vec3 {
        let (nx, ny, nz) = unpack_image(img);
        self.image_offset_of(nx, ny, nz, gamma_ref)
    }

    /// [`LeBox::image_offset`] of the image `(nx, ny, nz)` given by its indices.
    #[inline(always)]
    pub fn image_offset_of(&self, nx: i32, ny: i32, nz: i32, gamma_ref: f64) -> Vec3 {
        let (nx, ny, nz) = (nx as f64, ny as f64, nz as f64);
        Vec3::new(
            nx * self.l + ny * self.shift_rel(gamma_ref),
            ny * self.l,
            nz * self.l,
        )
    }

    /// All 125 image offsets, indexed by [`Image`], for the current strain.
    pub fn offset_table(&self, gamma_ref: f64) -> [Vec3; 125] {
        let mut t = [Vec3::zeros(); 125];
        for (c, v) in t.iter_mut().enumerate() {
            *v = self.image_offset(c as Image, gamma_ref);
        }
        t
    }

    /// Minimum image of `d = r_i - r_j` under Lees–Edwards (wrap `y` first, then shift `x`)
    /// with the image that realises it: the result is `d - image_offset(image)`.
    /// Valid for `|d|` components below `1.5 L` (positions within half a box of `[0, L)`).
    #[inline]
    pub fn min_image(&self, d: Vec3, gamma_ref: f64) -> (Vec3, Image) {
        let inv = 1.0 / self.l;
        let ny = (d.y * inv).round();
        let mut r = d;
        r.y -= ny * self.l;
        r.x -= ny * self.shift_rel(gamma_ref);
        let nx = (r.x * inv).round();
        r.x -= nx * self.l;
        let nz = (r.z * inv).round();
        r.z -= nz * self.l;
        (r, pack_image(nx as i32, ny as i32, nz as i32))
    }

    /// Lab-frame relative velocity from peculiar velocities, SPEC §1:
    /// `v_i - v_j = (u_i - u_j) + gammadot * r_ij,y * e_x` (u peculiar). Across the `y`
    /// boundary `r_ij,y` already includes `±L`, which is the image velocity jump.
    #[inline(always)]
    pub fn lab_relative_velocity(&self, du: Vec3, r_ij: Vec3) -> Vec3 {
        Vec3::new(du.x + self.gammadot * r_ij.y, du.y, du.z)
    }

    /// The image velocity jump `gammadot L` in `x` of the box above.
    pub fn image_velocity_jump(&self) -> f64 {
        self.gammadot * self.l
    }

    /// Map a position into the primary box `[0, L)^3`, applying the Lees–Edwards `x`
    /// shift when `y` is wrapped. Peculiar velocities are unchanged by the wrap.
    #[inline]
    pub fn wrap(&self, r: Vec3) -> Vec3 {
        let l = self.l;
        let mut p = r;
        let ny = (p.y / l).floor();
        p.y -= ny * l;
        p.x -= ny * self.shift_rel(self.gamma_ref());
        p.x -= (p.x / l).floor() * l;
        p.z -= (p.z / l).floor() * l;
        // floor can leave exactly L after round-off
        for c in p.iter_mut() {
            if *c >= l {
                *c -= l;
            }
            if *c < 0.0 {
                *c = 0.0;
            }
        }
        p
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn image_codes_round_trip() {
        for nx in -2..=2 {
            for ny in -2..=2 {
                for nz in -2..=2 {
                    assert_eq!(unpack_image(pack_image(nx, ny, nz)), (nx, ny, nz));
                }
            }
        }
        assert_eq!(unpack_image(IMAGE_ZERO), (0, 0, 0));
    }

    #[test]
    fn min_image_crosses_the_sheared_boundary() {
        let b = LeBox {
            l: 10.0,
            gamma: 0.13,
            gammadot: 0.0,
        };
        // j near the top, i near the bottom: the image of j below is shifted by -gamma L
        let ri = Vec3::new(5.0, 0.2, 5.0);
        let rj = Vec3::new(5.0 + 1.3 + 0.1, 9.9, 5.0);
        let (r, img) = b.min_image(ri - rj, b.gamma_ref());
        assert!((r - Vec3::new(-0.1, 0.3, 0.0)).norm() < 1e-12, "{r:?}");
        assert_eq!(r, ri - rj - b.image_offset(img, b.gamma_ref()));
        // antisymmetry, bit for bit
        let (r2, _) = b.min_image(rj - ri, b.gamma_ref());
        assert_eq!(r2, -r);
    }

    #[test]
    fn lab_velocity_carries_the_image_jump() {
        let b = LeBox {
            l: 10.0,
            gamma: 0.0,
            gammadot: 0.01,
        };
        // same peculiar velocity, one across the y boundary: the lab difference is gammadot*r_y
        let r = Vec3::new(0.0, 0.5, 0.0);
        let v = b.lab_relative_velocity(Vec3::zeros(), r);
        assert!((v.x - 0.005).abs() < 1e-15);
        assert_eq!(b.image_velocity_jump(), 0.1);
    }

    #[test]
    fn wrap_applies_the_shift() {
        let b = LeBox {
            l: 10.0,
            gamma: 0.2,
            gammadot: 0.0,
        };
        let p = b.wrap(Vec3::new(1.0, 10.5, -0.5));
        assert!((p - Vec3::new(9.0, 0.5, 9.5)).norm() < 1e-12, "{p:?}");
    }
}
