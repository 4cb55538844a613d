//! The liquid-region refresh (`RefreshScope::Region`) on a real packing: the same bits
//! as the full refresh wherever it recomputes, nothing changed elsewhere, the same
//! re-triangulation criterion, and both instruction-set builds alike.

use wetgran::geometry::delaunay::NONE;
use wetgran::geometry::pore::{
    PoreNetwork, RefreshReport, RefreshScope, WallExclusion, WallPlane, CELL_INVERTED,
    FACE_NON_DELAUNAY,
};

mod common;

/// Counts allocations (`common::allocations`).
#[global_allocator]
static GLOBAL: common::Counting = common::Counting;

/// The network's geometry, eligibility and report as bytes: equal bytes mean equal bits, NaN
/// included.
fn bytes(n: &PoreNetwork) -> Vec<u8> {
    let all = (
        n.cells(),
        n.faces(),
        n.edges(),
        n.vertex_eligible(),
        n.last_refresh(),
    );
    bincode::serde::encode_to_vec(all, bincode::config::standard()).expect("serializes")
}

fn load(name: &str) -> (Vec<[f64; 3]>, Vec<f64>) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name);
    let s = wetgran::cli::network::load_spheres_csv(&path).unwrap_or_else(|e| panic!("{e}"));
    (s.pos.iter().map(|p| [p.x, p.y, p.z]).collect(), s.radius)
}

/// The step's liquid stage (eligibility for the world's walls, then the region refresh)
/// allocates nothing once its scratch has room, also when a wall moves and grains cross the
/// exclusion distance.
#[test]
fn liquid_stage_allocates_nothing_per_step() {
    let (mut w, p, mut ws) = common::setup(common::SMALL_POUR);
    common::advance(&mut w, &p, &mut ws, 140);
    common::attach_network(&mut w);
    let side = w
        .walls
        .iter()
        .position(|wl| wl.name == "x_min")
        .expect("box walls");
    let mut scratch = wetgran::step::liquid::geometry::PoreScratch::default();
    wetgran::step::liquid::geometry::refresh(&mut w, &p, &mut scratch).unwrap();
    let first = common::network(&w).vertex_eligible().to_vec();
    let before = common::allocations();
    for _ in 0..5 {
        w.walls[side].offset += 0.1;
        wetgran::step::liquid::geometry::refresh(&mut w, &p, &mut scratch).unwrap();
    }
    let allocs = common::allocations() - before;
    let changed = common::network(&w)
        .vertex_eligible()
        .iter()
        .zip(&first)
        .filter(|(a, b)| a != b)
        .count();
    assert!(
        changed > 0,
        "the wall must move grains across the exclusion distance"
    );
    assert_eq!(allocs, 0, "the liquid stage allocated");
}

/// A network equals its copy and the geometry derived afresh on its (shared) topology, as
/// after a checkpoint's load, also with a flat cell whose circumcentre is NaN (the CD packing
/// at ε_A = 1 % has one): equality of the geometry is bitwise. And one changed bit makes it
/// unequal.
#[test]
fn network_equality_is_bitwise() {
    let (e0, radius) = load("cd_n5000_e0.csv.zst");
    let (e1, _) = load("cd_n5000_e1.csv.zst");
    let mut net = PoreNetwork::build(&e0, &radius).expect("triangulates");
    net.refresh(&e1, &radius, RefreshScope::All).unwrap();
    let nan = net
        .cells()
        .circumcentre
        .iter()
        .flatten()
        .filter(|x| x.is_nan())
        .count();
    assert!(nan > 0, "the case needs a NaN circumcentre");
    assert!(net == net.clone());
    let derived = PoreNetwork::on_shared(
        net.shared_topology().clone(),
        Some(net.vertex_eligible()),
        &e1,
        &radius,
    )
    .unwrap();
    assert!(
        derived == net,
        "the geometry derived on the topology equals the refreshed one"
    );
    // One grain moved by one ulp in x.
    let mut other = net.clone();
    let mut moved = e1.clone();
    moved[7][0] = f64::from_bits(moved[7][0].to_bits() ^ 1);
    other.refresh(&moved, &radius, RefreshScope::All).unwrap();
    assert!(
        other != net,
        "a grain moved by one ulp must change the network"
    );
}

#[test]
fn region_refresh_has_the_full_refresh_bits_where_it_refreshes() {
    let (_, radius) = load("cd_n5000_e0.csv.zst");
    let (rf, rr) = region_against_full(&radius);
    // The wall layers hold every poke-through cell and most inverted ones, and a third of the
    // cells: what the region refresh skips.
    assert_eq!(rr.poke_through_cells, 0);
    assert!(
        rf.poke_through_cells > 3000 && rf.inverted_cells > 1000,
        "{rf:?}"
    );
    assert!(rr.inverted_cells < 10, "{rr:?}");
}

/// The same with unequal radii (each drawn from [0.9, 1] R): the polydisperse path, whose
/// transcendental parts run in lanes, gives the full refresh's bits in the region too.
#[test]
fn region_refresh_has_the_full_refresh_bits_with_unequal_radii() {
    let (_, radius) = load("cd_n5000_e0.csv.zst");
    // A fixed scramble in [0.9, 1): no RNG needed for a reproducible spread.
    let radius: Vec<f64> = radius
        .iter()
        .enumerate()
        .map(|(i, r)| r * (1.0 - 0.1 * ((i * 7919) % 1000) as f64 / 1000.0))
        .collect();
    let (rf, rr) = region_against_full(&radius);
    assert!(
        rf.inverted_cells > 1000 && rr.inverted_cells < 10,
        "{rf:?} {rr:?}"
    );
    assert!(rf.poke_through_cells > 0 && rf.clamped_cells > 0, "{rf:?}");
}

/// Builds the CD network at ε_A = 0 with radii `radius`, refreshes it at ε_A = 1 % fully and by
/// region (walls one radius beyond the extreme centres) and checks that the region refresh
/// has the full refresh's bits wherever it recomputes and the built network's elsewhere.
/// Returns the two reports.
fn region_against_full(radius: &[f64]) -> (RefreshReport, RefreshReport) {
    let radius = radius.to_vec();
    let (e0, _) = load("cd_n5000_e0.csv.zst");
    let (e1, _) = load("cd_n5000_e1.csv.zst");
    let built = PoreNetwork::build(&e0, &radius).expect("triangulates");
    // Before any wall is set every element is eligible: the region refresh is the full one.
    let (mut a, mut b) = (built.clone(), built.clone());
    a.refresh(&e1, &radius, RefreshScope::All).unwrap();
    b.refresh(&e1, &radius, RefreshScope::Region).unwrap();
    // Bitwise equality (`network_equality_is_bitwise`), and the same bytes.
    assert!(
        a == b && bytes(&a) == bytes(&b),
        "region refresh without walls differs from the full refresh"
    );
    assert_eq!(b.region_size().cells as usize, built.topology().num_cells());
    // Walls one radius beyond the extreme centres (the grains of a CD compaction touch them).
    let walls = WallPlane::box_around(&e1, 1.0).unwrap();
    let excl = WallExclusion::for_radius(1.0);
    let mut full = built.clone();
    full.update_eligibility(&e1, &walls, excl).unwrap();
    let mut region = full.clone();
    let unrefreshed = full.clone();
    let rf = full.refresh(&e1, &radius, RefreshScope::All).unwrap();
    let rr = region.refresh(&e1, &radius, RefreshScope::Region).unwrap();
    // The scalar reference gives the same bytes as the build the CPU runs.
    let mut other = unrefreshed.clone();
    assert_eq!(
        other
            .refresh_reference(&e1, &radius, RefreshScope::Region)
            .unwrap(),
        rr
    );
    assert!(
        bytes(&other) == bytes(&region),
        "the reference region refresh differs from the dispatched build's"
    );

    let t = built.topology();
    let ve = region.vertex_eligible();
    let in_region = |c: u32| {
        c != NONE
            && t.cells[c as usize]
                .iter()
                .filter(|&&v| ve[v as usize])
                .count()
                >= 3
    };
    let bits = |x: f64| x.to_bits();
    let (cf, cr, c0) = (full.cells(), region.cells(), built.cells());
    let mut n_cells = 0;
    let mut inverted = 0;
    for c in 0..t.num_cells() {
        let src = if in_region(c as u32) { cf } else { c0 };
        n_cells += u32::from(in_region(c as u32));
        inverted += u32::from(in_region(c as u32) && cf.flags[c] & CELL_INVERTED != 0);
        for (a, b) in [
            (&cr.volume, &src.volume),
            (&cr.grain_volume, &src.grain_volume),
            (&cr.pore_volume, &src.pore_volume),
            (&cr.circumradius, &src.circumradius),
            (&cr.pore_radius, &src.pore_radius),
        ] {
            assert_eq!(bits(a[c]), bits(b[c]), "cell {c}");
        }
        assert_eq!(cr.circumcentre[c].map(bits), src.circumcentre[c].map(bits));
        assert_eq!(cr.flags[c], src.flags[c], "cell {c}");
    }
    let (ff, fr, f0) = (full.faces(), region.faces(), built.faces());
    let mut n_faces = 0;
    let mut non_delaunay = 0;
    for f in 0..t.num_faces() {
        let [a, b] = t.face_cells[f];
        let (ra, rb) = (in_region(a), in_region(b));
        let src = if ra || rb { ff } else { f0 };
        n_faces += u32::from(ra || rb);
        for (x, y) in [
            (&fr.area, &src.area),
            (&fr.void_area, &src.void_area),
            (&fr.throat_radius, &src.throat_radius),
        ] {
            assert_eq!(bits(x[f]), bits(y[f]), "face {f}");
        }
        let tested = ra && rb;
        let want = if ra != rb {
            ff.flags[f] & !FACE_NON_DELAUNAY
        } else {
            src.flags[f]
        };
        assert_eq!(fr.flags[f], want, "face {f}");
        non_delaunay += u32::from(tested && ff.flags[f] & FACE_NON_DELAUNAY != 0);
    }
    let (ef, er, e0a) = (full.edges(), region.edges(), built.edges());
    let mut of_region = vec![false; t.num_edges()];
    for c in 0..t.num_cells() {
        for &e in &t.cell_edges[c] {
            of_region[e as usize] |= in_region(c as u32);
        }
    }
    for (e, (&[a, b], &of_cell)) in t.edges.iter().zip(&of_region).enumerate() {
        let on = of_cell || (ve[a as usize] && ve[b as usize]);
        let src = if on { ef } else { e0a };
        assert_eq!(bits(er.length[e]), bits(src.length[e]), "edge {e}");
        assert_eq!(bits(er.gap[e]), bits(src.gap[e]), "edge {e}");
    }

    // The report counts the region; the liquid region's defects are the full refresh's.
    assert_eq!(rr.inverted_cells, inverted);
    assert_eq!(rr.non_delaunay_faces, non_delaunay);
    assert_eq!(region.eligible_defects(), full.eligible_defects());
    let size = region.region_size();
    assert_eq!((size.cells, size.faces), (n_cells, n_faces));
    assert!(
        3 * size.cells < 2 * t.num_cells() as u32 + 3_000,
        "{size:?}"
    );

    // A step's network work, the top wall lowered by 0.05 R and back (a few grains change
    // eligibility, so the incremental update runs): no allocation.
    let mut lowered = walls;
    lowered[5].offset += 0.05;
    let before = common::allocations();
    for w in [&lowered, &walls, &lowered, &walls] {
        region.update_eligibility(&e1, &w[..], excl).unwrap();
        region.refresh(&e1, &radius, RefreshScope::Region).unwrap();
    }
    let allocs = common::allocations() - before;
    let mut probe = region.clone();
    probe.update_eligibility(&e1, &lowered, excl).unwrap();
    let changed = (0..e1.len())
        .filter(|&v| probe.vertex_eligible()[v] != region.vertex_eligible()[v])
        .count();
    assert!((1..100).contains(&changed), "{changed} grains changed");
    // One allocation: the first update of this clone reserves its scratch list.
    assert_eq!(allocs, 1, "a region step allocated");
    (rf, rr)
}
