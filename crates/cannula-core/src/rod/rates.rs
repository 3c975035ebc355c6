//! The right-hand side of the rod pass on one section: the state's rates and the linearised
//! rates of a tangent column, both on the constitutive kernel ([`Section`]).

use super::slots::{within, Slots};
use crate::backbone::frame_rates;
use crate::math::rotation::Angles;
use crate::models::loaded::Loads;
use crate::section::{Local, Section, Shift};
use nalgebra::{Vector2, Vector3};

/// What loads add to one section: 1/Σ EI of the tubes present [1/(N·m²)] and the sum of their
/// distributed forces [N/m] (world frame). Unused without loads.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct SectionLoad {
    pub(crate) inv_ei: f64,
    pub(crate) force: Vector3<f64>,
}

impl SectionLoad {
    /// For section `sec` of a robot of `n` tubes under `loads`.
    pub(crate) fn new(sec: &Section, n: usize, loads: &Loads) -> SectionLoad {
        let total: f64 = (0..n).filter(|&i| sec.present[i]).map(|i| sec.ei[i]).sum();
        let force = (0..n).filter(|&i| sec.present[i]).map(|i| loads.distributed[i]).sum();
        SectionLoad { inv_ei: 1.0 / total, force }
    }

    /// For every section of a problem.
    pub(crate) fn all(sections: &[Section], n: usize, loads: &Loads) -> Vec<SectionLoad> {
        sections.iter().map(|s| SectionLoad::new(s, n, loads)).collect()
    }
}

/// A section and what loads add to it.
#[derive(Clone, Copy)]
pub(crate) struct Piece<'a> {
    pub(crate) section: &'a Section,
    pub(crate) load: SectionLoad,
}

#[inline(always)]
pub(crate) fn v3(y: &[f64], o: usize) -> Vector3<f64> {
    Vector3::new(y[o], y[o + 1], y[o + 2])
}

#[inline(always)]
fn put(dy: &mut [f64], o: usize, v: Vector3<f64>) {
    dy[o..o + 3].copy_from_slice(v.as_slice());
}

/// The frame's columns at offset `o`.
#[inline(always)]
pub(crate) fn columns(y: &[f64], o: usize) -> [Vector3<f64>; 3] {
    [v3(y, o), v3(y, o + 3), v3(y, o + 6)]
}

/// Per-point quantities every tangent column reuses: w_i ∂z_i/∂ψ_i = w_i (−z_iy, z_ix) and ū·z_i.
pub(crate) struct Shared<const N: usize> {
    wperp: [Vector2<f64>; N],
    uz: [f64; N],
}

impl Piece<'_> {
    /// z_i, ū and u*_iz at `s` (ū with the moment's part under loads), and the slide of each
    /// varying tube's precurvature if `slide`; the sines and cosines of ψ from `angles`.
    #[inline(always)]
    pub(crate) fn local<const N: usize>(
        &self,
        s: f64,
        y: &[f64],
        at: Slots,
        (slide, loaded): (bool, bool),
        angles: &mut impl Angles,
    ) -> (Local<N>, Shift<N>) {
        let psi = &y[Slots::PSI..Slots::PSI + N];
        let (mut l, shift) = self.section.local_in::<N>(s, psi, slide, angles);
        if loaded {
            let c = columns(y, at.r);
            let m = v3(y, at.m());
            l.u += Vector2::new(c[0].dot(&m), c[1].dot(&m)) * self.load.inv_ei;
        }
        (l, shift)
    }

    /// The state's rates from the point's [`Local`]: ψ', q', the energy density, and with
    /// `frame` R', p' (and n', m' with `loaded`).
    #[inline(always)]
    pub(crate) fn rates<const N: usize>(
        &self,
        l: &Local<N>,
        y: &[f64],
        dy: &mut [f64],
        (at, frame, loaded): (Slots, bool, bool),
    ) {
        let sec = self.section;
        let q = at.q();
        for i in 0..N {
            dy[i] = y[q + i] + l.twist[i];
        }
        dy[q..q + N].copy_from_slice(&sec.twist_acceleration(l));
        dy[at.energy()] = sec.energy_density(l, &y[q..q + N]);
        if frame {
            frame_rates(y, dy, at.r, at.p(), &l.u);
        }
        if loaded {
            put(dy, at.nf(), -self.load.force);
            put(dy, at.m(), -v3(y, at.r + 6).cross(&v3(y, at.nf())));
        }
    }

    /// What the tangent columns at one point share.
    #[inline(always)]
    pub(crate) fn shared<const N: usize>(&self, l: &Local<N>) -> Shared<N> {
        let mut s = Shared { wperp: [Vector2::zeros(); N], uz: [0.0; N] };
        for i in 0..N {
            s.wperp[i] = self.section.weight[i] * Vector2::new(-l.z[i].y, l.z[i].x);
            s.uz[i] = l.u.dot(&l.z[i]);
        }
        s
    }

    /// The linearised rates of the tangent column at `o` into `dy`; `slide = Some((shift, j))`
    /// adds the forcing of tube j's precurvature sliding with β_j (its β column).
    #[inline(always)]
    pub(crate) fn tangent_rates<const N: usize>(
        &self,
        (l, shared): (&Local<N>, &Shared<N>),
        y: &[f64],
        dy: &mut [f64],
        (at, o, loaded): (Slots, usize, bool),
        slide: Option<(&Shift<N>, usize)>,
    ) {
        let sec = self.section;
        let q = N;
        let mut du = Vector2::zeros();
        for i in 0..N {
            du += y[o + i] * shared.wperp[i];
        }
        let (r, p, nf, m) = (o + within::r(N), o + within::p(N), o + within::nf(N), o + within::m(N));
        let frame = if loaded {
            let c = columns(y, at.r);
            let dc = columns(y, r);
            let (mm, dm) = (v3(y, at.m()), v3(y, m));
            du += Vector2::new(dc[0].dot(&mm) + c[0].dot(&dm), dc[1].dot(&mm) + c[1].dot(&dm)) * self.load.inv_ei;
            Some((c, dc))
        } else {
            None
        };
        if let Some((shift, j)) = slide {
            du += sec.weight[j] * shift.dz[j];
        }
        for i in 0..N {
            dy[o + i] = y[o + q + i];
            let z = l.z[i];
            dy[o + q + i] = sec.ratio[i] * (du.x * z.y - du.y * z.x + y[o + i] * shared.uz[i]);
        }
        if let Some((shift, j)) = slide {
            let d = shift.dz[j];
            dy[o + j] += shift.dtwist[j];
            dy[o + q + j] += sec.ratio[j] * (l.u.x * d.y - l.u.y * d.x);
        }
        if let Some((c, dc)) = frame {
            let u = l.u;
            let nn = v3(y, at.nf());
            let dn = v3(y, nf);
            put(dy, r, -du.y * c[2] - u.y * dc[2]);
            put(dy, r + 3, du.x * c[2] + u.x * dc[2]);
            put(dy, r + 6, du.y * c[0] + u.y * dc[0] - du.x * c[1] - u.x * dc[1]);
            put(dy, p, dc[2]);
            put(dy, nf, Vector3::zeros());
            put(dy, m, -dc[2].cross(&nn) - c[2].cross(&dn));
        }
    }
}

/// vee(skew(Aᵀ B)) for frames given by columns: the small rotation of B relative to A in A's
/// axes, w = ((a2·b1 − a1·b2), (a0·b2 − a2·b0), (a1·b0 − a0·b1))/2.
#[inline(always)]
pub(crate) fn relative_rotation(a: [Vector3<f64>; 3], b: [Vector3<f64>; 3]) -> Vector3<f64> {
    0.5 * Vector3::new(
        a[2].dot(&b[1]) - a[1].dot(&b[2]),
        a[0].dot(&b[2]) - a[2].dot(&b[0]),
        a[1].dot(&b[0]) - a[0].dot(&b[1]),
    )
}
