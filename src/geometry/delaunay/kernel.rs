//! Bowyer–Watson insertion with an infinite vertex, on Shewchuk's exact predicates.
//!
//! Conventions (robust's sign convention throughout):
//! * a finite tet `(a, b, c, d)` is stored positively oriented: `orient3d(a, b, c, d) > 0`;
//! * `nb[t][k]` is the tet across the face opposite `v[t][k]`;
//! * the hull is closed by "infinite" tets holding [`INF`]; an infinite tet is positive when
//!   putting any point strictly outside its finite (hull) face into the `INF` slot gives
//!   `orient3d > 0`, so replacing a vertex by an inserted point keeps every tet positive.
//!
//! Conflict rule: a finite tet conflicts with `q` when `q` is inside its circumsphere, decided by
//! `insphere` and, on an exact tie (cospherical points), by symbolic perturbation (see
//! [`Kernel::in_sphere_sos`]); the triangulation of cospherical sets therefore depends on the
//! point indices only, not on the insertion order. An infinite tet conflicts when `q` is strictly
//! outside its hull face, or exactly in the hull face's plane and inside that face's circumcircle,
//! which is the same as inside the circumsphere of the finite tet behind it (same perturbed test).
//! That second clause is what keeps coplanar hull faces from producing zero-volume tets.

use super::predicates::{c3, insphere_filtered, orient3d_inline};
use super::topology::RING_SLOTS;
use super::DelaunayError;
use robust::{orient3d, Coord3D};

/// The infinite vertex.
pub const INF: u32 = u32::MAX;
/// Marks a slot of the tet pool that is on the free list.
const DEAD: u32 = u32::MAX - 1;

#[derive(Clone, Copy)]
pub struct Tet {
    pub v: [u32; 4],
    pub nb: [u32; 4],
}

pub struct Kernel<'a> {
    pts: &'a [[f64; 3]],
    /// Tet pool: vertices and neighbours side by side, since nearly every access needs both.
    pub t: Vec<Tet>,
    /// Per tet: `epoch` = in the current cavity, `epoch + 1` = tested, not in conflict.
    mark: Vec<u32>,
    epoch: u32,
    free: Vec<u32>,
    hint: u32,
    rng: u32,
    // Scratch buffers reused by every insertion.
    stack: Vec<u32>,
    cavity: Vec<u32>,
    boundary: Vec<(u32, u8)>,
    /// Open-addressing table pairing the new tets across their faces through q, keyed by the
    /// directed edge each such face shares with the cavity boundary (see [`NEW_FACES`]). Only
    /// looked up, never iterated, so the hash does not influence any result.
    /// An entry is live only while its stamp equals the current insertion's epoch, so the table
    /// never needs clearing.
    table: Vec<Link>,
    /// The new tets of the current insertion and the slot of the inserted point in each.
    fresh: Vec<(u32, u8)>,
}

/// Entry of the link table: directed edge key, the new tet holding it, the epoch.
#[derive(Clone, Copy)]
struct Link {
    key: u64,
    tet: u32,
    stamp: u32,
}

const NO_LINK: Link = Link {
    key: 0,
    tet: 0,
    stamp: 0,
};

/// Table slot of a directed edge key (multiplicative hashing: the high bits of the product).
#[inline(always)]
fn slot_hash(key: u64, mask: usize) -> usize {
    (key.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 40) as usize & mask
}

/// `NEW_FACES[k]`: for a new tet whose slot k holds the inserted point, each face through that
/// point as (opposite slot j, the two other slots s0, s1), with (k, j, s0, s1) an even
/// permutation: then `orient3d(q, v_j, v_s0, v_s1) > 0`, and in the new tet across that face
/// (whose far vertex is on the other side of the plane through q, v_s0, v_s1) the same rule
/// lists the shared edge as (v_s1, v_s0): each directed edge of the cavity boundary belongs to
/// exactly one new tet. A fixed three-entry list, so the pairing loop has no skipped iteration.
const NEW_FACES: [[(u8, u8, u8); 3]; 4] = new_faces();

const fn new_faces() -> [[(u8, u8, u8); 3]; 4] {
    let mut t = [[(0u8, 0u8, 0u8); 3]; 4];
    let mut k = 0;
    while k < 4 {
        let mut m = 0;
        let mut j = 0;
        while j < 4 {
            if j != k {
                let (s0, s1) = RING_SLOTS[k][j];
                t[k][m] = (j as u8, s0, s1);
                m += 1;
            }
            j += 1;
        }
        k += 1;
    }
    t
}

impl<'a> Kernel<'a> {
    /// Starts from the tetrahedron `first` (any orientation, non-coplanar) and its four infinite
    /// neighbours.
    pub fn new(pts: &'a [[f64; 3]], mut first: [u32; 4]) -> Self {
        let cap = 7 * pts.len() + 16;
        let mut k = Kernel {
            pts,
            t: Vec::with_capacity(cap),
            mark: Vec::with_capacity(cap),
            epoch: 0,
            free: Vec::new(),
            hint: 0,
            rng: 0x2545_F491,
            stack: Vec::new(),
            cavity: Vec::new(),
            boundary: Vec::new(),
            table: vec![NO_LINK; 1024],
            fresh: Vec::new(),
        };
        if k.orient(first) < 0.0 {
            first.swap(2, 3);
        }
        k.t.push(Tet {
            v: first,
            nb: [1, 2, 3, 4],
        });
        for kk in 0..4 {
            let mut w = first;
            w[kk] = INF;
            // Swapping two finite vertices turns "INF on the inner side" into "on the outer side".
            w.swap((kk + 1) % 4, (kk + 2) % 4);
            let mut n = [0u32; 4];
            for s in 0..4 {
                if w[s] == INF {
                    n[s] = 0;
                } else {
                    let j = first.iter().position(|&x| x == w[s]).unwrap_or(0);
                    n[s] = 1 + j as u32;
                }
            }
            k.t.push(Tet { v: w, nb: n });
        }
        k.mark.resize(5, 0);
        k
    }

    #[inline(always)]
    fn p(&self, i: u32) -> Coord3D<f64> {
        c3(self.pts[i as usize])
    }

    #[inline(always)]
    fn orient(&self, t: [u32; 4]) -> f64 {
        orient3d(self.p(t[0]), self.p(t[1]), self.p(t[2]), self.p(t[3]))
    }

    /// `orient3d` of tet `t` with slot `k` replaced by the point `q`.
    #[inline(always)]
    fn orient_with(&self, t: [u32; 4], k: usize, q: [f64; 3]) -> f64 {
        let mut c = [
            self.pt_or_q(t[0], q),
            self.pt_or_q(t[1], q),
            self.pt_or_q(t[2], q),
            self.pt_or_q(t[3], q),
        ];
        c[k] = q;
        orient3d_inline(c[0], c[1], c[2], c[3])
    }

    #[inline(always)]
    fn pt_or_q(&self, i: u32, q: [f64; 3]) -> [f64; 3] {
        if i >= DEAD {
            q
        } else {
            self.pts[i as usize]
        }
    }

    #[inline(always)]
    fn inf_slot(t: &[u32; 4]) -> Option<usize> {
        t.iter().position(|&x| x == INF)
    }

    #[inline(always)]
    fn next_rand(&mut self) -> u32 {
        // xorshift32: only decides which face a walk tests first (breaks walk cycles on
        // degenerate inputs); fixed seed, so the walk is reproducible.
        let mut x = self.rng;
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        self.rng = x;
        x
    }

    /// Whether point `qi` is inside the circumsphere of the positive finite tet `t`, with exact
    /// ties broken by Simulation of Simplicity on the lifted coordinate.
    ///
    /// Lift each point to w = |p|² + δ_p with infinitesimal δ, larger for lower point index.
    /// `q` is inside when the affine interpolant of the tet's lifted values exceeds w_q at q:
    /// s = Σ_i λ_i δ_i − δ_q, with λ_i the barycentric coordinates of q in the tet. The sign of s
    /// is the sign of its dominant nonzero term: −1 if q has the largest δ; otherwise sign(λ_i) =
    /// sign(orient3d(tet with slot i replaced by q)) for the dominant vertex i, skipping vertices
    /// with λ_i = 0. This is a consistent perturbation (a regular triangulation with infinitesimal
    /// weights), so the result is a valid Delaunay triangulation without flat cells; lower
    /// index first reproduces TetGen's cell counts on lattices.
    #[inline(always)]
    fn in_sphere_sos(&self, t: [u32; 4], qi: u32, q: [f64; 3]) -> bool {
        let pt = |i: u32| self.pts[i as usize];
        let s = insphere_filtered(pt(t[0]), pt(t[1]), pt(t[2]), pt(t[3]), q);
        if s != 0.0 {
            return s > 0.0;
        }
        self.in_sphere_tie(t, qi)
    }

    /// The symbolic-perturbation tie break of [`Kernel::in_sphere_sos`]: rare, so kept out of
    /// line to leave the inlined fast path small.
    #[cold]
    #[inline(never)]
    fn in_sphere_tie(&self, t: [u32; 4], qi: u32) -> bool {
        let q = self.pts[qi as usize];
        let mut slots = [0usize, 1, 2, 3];
        slots.sort_unstable_by_key(|&i| t[i]);
        for &i in &slots {
            if qi < t[i] {
                return false;
            }
            let o = self.orient_with(t, i, q);
            if o != 0.0 {
                return o > 0.0;
            }
        }
        false
    }

    #[inline(always)]
    fn conflicts(&self, t: u32, qi: u32, q: [f64; 3]) -> bool {
        let v = self.t[t as usize].v;
        match Self::inf_slot(&v) {
            None => self.in_sphere_sos(v, qi, q),
            Some(s) => {
                let o = self.orient_with(v, s, q);
                if o > 0.0 {
                    true
                } else if o < 0.0 {
                    false
                } else {
                    let f = self.t[t as usize].nb[s];
                    self.in_sphere_sos(self.t[f as usize].v, qi, q)
                }
            }
        }
    }

    /// A tet in conflict with `q`: the finite tet containing it, or an infinite tet whose hull
    /// face sees it strictly.
    fn locate(&mut self, qi: u32) -> u32 {
        let q = self.pts[qi as usize];
        let mut t = self.hint;
        if let Some(s) = Self::inf_slot(&self.t[t as usize].v) {
            t = self.t[t as usize].nb[s];
        }
        // A visibility walk with a random first face terminates with probability 1; the cap only
        // guards against a bug, falling back to a linear scan.
        let max_steps = 4 * self.t.len() + 64;
        // The face just crossed is not tested again: seen from this side q is strictly in
        // front of it (exact signs), so it would never be chosen; skipping it changes nothing
        // but the cost. A finite tet's four neighbours are distinct, so only that face is skipped.
        let mut prev = DEAD;
        for _ in 0..max_steps {
            let Tet { v, nb } = self.t[t as usize];
            let start = (self.next_rand() & 3) as usize;
            let mut next = None;
            for i in 0..4 {
                let k = (start + i) & 3;
                if nb[k] != prev && self.orient_with(v, k, q) < 0.0 {
                    next = Some(nb[k]);
                    break;
                }
            }
            match next {
                None => return t,
                Some(u) => {
                    prev = t;
                    t = u;
                    if self.t[t as usize].v.contains(&INF) {
                        return t;
                    }
                }
            }
        }
        (0..self.t.len() as u32)
            .find(|&t| self.t[t as usize].v[0] != DEAD && self.conflicts(t, qi, q))
            .unwrap_or(self.hint)
    }

    fn alloc(&mut self) -> u32 {
        if let Some(t) = self.free.pop() {
            t
        } else {
            self.t.push(Tet {
                v: [DEAD; 4],
                nb: [DEAD; 4],
            });
            self.mark.push(0);
            (self.t.len() - 1) as u32
        }
    }

    /// Inserts point `pi` (not a duplicate of an inserted point).
    pub fn insert(&mut self, pi: u32) -> Result<(), DelaunayError> {
        let t0 = self.locate(pi);
        let q = self.pts[pi as usize];
        if !self.conflicts(t0, pi, q) {
            return Err(DelaunayError::Internal(format!(
                "point {pi}: located tet {t0} is not in conflict"
            )));
        }
        self.epoch = self.epoch.wrapping_add(2);
        if self.epoch < 2 {
            // Wrapped around: clear stale marks and links so old values cannot alias the new
            // epoch.
            self.mark.iter_mut().for_each(|m| *m = 0);
            self.table.iter_mut().for_each(|l| *l = NO_LINK);
            self.epoch = 2;
        }
        let ein = self.epoch;
        let eout = ein + 1;
        self.stack.clear();
        self.cavity.clear();
        self.boundary.clear();
        self.mark[t0 as usize] = ein;
        self.stack.push(t0);
        while let Some(t) = self.stack.pop() {
            self.cavity.push(t);
            let nb = self.t[t as usize].nb;
            // The conflict tests below read the neighbours' vertices, scattered in the pool.
            for &u in &nb {
                super::prefetch(self.t.get(u as usize));
            }
            let ms = nb.map(|u| self.mark[u as usize]);
            // Neighbours not yet in the cavity, as a bit set: whether a neighbour is already in
            // is a coin flip, so testing it slot by slot mispredicts; walking the set bits costs
            // one loop exit instead. A tet's four neighbours are distinct, so `ms` stays valid.
            let mut todo = (0..4).fold(0u8, |acc, k| acc | (u8::from(ms[k] != ein) << k));
            while todo != 0 {
                let k = todo.trailing_zeros() as u8;
                todo &= todo - 1;
                let u = nb[k as usize];
                let m = ms[k as usize];
                if m != eout && self.conflicts(u, pi, q) {
                    self.mark[u as usize] = ein;
                    self.stack.push(u);
                } else {
                    self.mark[u as usize] = eout;
                    self.boundary.push((t, k));
                }
            }
        }

        // One new tet per boundary face: the cavity tet with the face's opposite vertex replaced
        // by q (same side of the face, so the orientation stays positive).
        // Each boundary face contributes 3 directed edge keys, each edge occurring once in each
        // direction. Pairing in two passes (insert every key, then look up every reverse key)
        // keeps the probe loops predictable: a single pass that either finds the partner or
        // parks the key branches on a coin flip per face. Load factor at most 1/4.
        let need = (12 * self.boundary.len()).next_power_of_two().max(1024);
        if self.table.len() < need {
            self.table = vec![NO_LINK; need];
        }
        let mask = self.table.len() - 1;
        let mut dup = false;
        self.fresh.clear();
        // The next hint: the last new finite tet, else the last new tet.
        let (mut last_finite, mut last_new) = (None, None);
        for bi in 0..self.boundary.len() {
            let (t, k) = self.boundary[bi];
            let k = k as usize;
            let nt = self.alloc();
            let Tet { v, nb } = self.t[t as usize];
            let outer = nb[k];
            // Slot k replaced lane-wise (a select per slot), not by a store at a variable index
            // into a copy: reading that copy back whole cannot be forwarded from the narrow
            // store and stalled the pipeline (12 % of the kernel's samples on the EPYC VM).
            let w = [0, 1, 2, 3].map(|s| if s == k { pi } else { v[s] });
            let n = [0, 1, 2, 3].map(|s| if s == k { outer } else { DEAD });
            self.t[nt as usize] = Tet { v: w, nb: n };
            self.mark[nt as usize] = 0;
            // The outer tet's slot facing t, found without a search loop (its position is a
            // coin flip for the branch predictor).
            let onb = self.t[outer as usize].nb;
            let j = usize::from(onb[1] == t)
                + 2 * usize::from(onb[2] == t)
                + 3 * usize::from(onb[3] == t);
            // (j is 0 when no slot holds t, and more than 3 only on a corrupt adjacency.)
            if onb.get(j) == Some(&t) {
                self.t[outer as usize].nb[j] = nt;
            }
            for &(_, s0, s1) in &NEW_FACES[k] {
                let key = (u64::from(w[s0 as usize]) << 32) | u64::from(w[s1 as usize]);
                let mut h = slot_hash(key, mask);
                while self.table[h].stamp == ein {
                    // Each directed edge of the cavity boundary belongs to one new tet: a
                    // repeat means a broken cavity (reported below, never paired twice).
                    dup |= self.table[h].key == key;
                    h = (h + 1) & mask;
                }
                self.table[h] = Link {
                    key,
                    tet: nt,
                    stamp: ein,
                };
            }
            self.fresh.push((nt, k as u8));
            if !w.contains(&INF) {
                last_finite = Some(nt);
            }
            last_new = Some(nt);
        }
        // Face opposite slot j holds q and the boundary edge a → b; the tet across holds it as
        // b → a.
        let mut paired = 0usize;
        for fi in 0..self.fresh.len() {
            let (nt, k) = self.fresh[fi];
            let w = self.t[nt as usize].v;
            for &(j, s0, s1) in &NEW_FACES[k as usize] {
                let partner = (u64::from(w[s1 as usize]) << 32) | u64::from(w[s0 as usize]);
                let mut h = slot_hash(partner, mask);
                loop {
                    let l = self.table[h];
                    if l.stamp != ein {
                        break;
                    }
                    if l.key == partner {
                        self.t[nt as usize].nb[j as usize] = l.tet;
                        paired += 1;
                        break;
                    }
                    h = (h + 1) & mask;
                }
            }
        }
        if dup || paired != 3 * self.boundary.len() {
            return Err(DelaunayError::Internal(format!(
                "point {pi}: cavity boundary is not closed"
            )));
        }
        for &t in &self.cavity {
            self.t[t as usize].v = [DEAD; 4];
        }
        self.free.extend_from_slice(&self.cavity);
        self.hint = last_finite.or(last_new).unwrap_or(self.hint);
        Ok(())
    }

    /// The per-tet mark array, one `u32` per pool slot, as a buffer for the caller (the kernel
    /// is done with it once the insertions are).
    pub fn take_marks(&mut self) -> Vec<u32> {
        std::mem::take(&mut self.mark)
    }

    /// Live finite tets and their (kernel-numbered) neighbours.
    pub fn finite_tets(&self) -> impl Iterator<Item = u32> + '_ {
        (0..self.t.len() as u32).filter(move |&t| {
            let v = &self.t[t as usize].v;
            v[0] != DEAD && !v.contains(&INF)
        })
    }
}
