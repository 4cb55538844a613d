//! Stage 7b: the capillary forces on the grains for the next step's solid stages (explicit
//! coupling, as in the paper): every isolated bridge by the scenario's law along its centre
//! line; every cluster's member bridges by the same law with the volume they hold at the
//! cluster's pressure (liquid_model.md §8.9: "Willett, with V = own or cluster value"); and
//! every meniscus pulling its three grains towards its throat (§3.2).

use super::gap;
use super::laws::BridgeError;
use super::pressure::{filled_sides, Body, Laws};
use crate::geometry::delaunay::{Triangulation, LOCAL_EDGES};
use crate::params::LiquidParams;
use crate::world::{contact_key, split_key, BodyForce, Liquid, PairForce, World};

/// The capillary forces of the liquid for the next step.
pub fn capillary_forces(
    world: &mut World,
    l: &LiquidParams,
    laws: Option<&Laws>,
) -> Result<(), BridgeError> {
    let Some(liq) = &world.liquid else {
        return Ok(());
    };
    let th = l.contact_angle;
    let law = super::law_for(l.law);
    let mut forces = std::mem::take(&mut world.coupling.pair_forces);
    let mut body_forces = std::mem::take(&mut world.coupling.meniscus_forces);
    forces.clear();
    body_forces.clear();
    let p = &world.particles;
    let pair = |i: u32, j: u32, v: f64| -> Result<PairForce, BridgeError> {
        let s = gap(world, i as usize, j as usize).max(0.0);
        let f = law.force_between(
            s,
            v,
            p.radius[i as usize],
            p.radius[j as usize],
            th,
            l.surface_tension,
        )?;
        Ok(PairForce {
            i,
            j,
            attraction: f,
        })
    };
    for b in &liq.bridges {
        let (i, j) = split_key(b.key);
        forces.push(pair(i, j, b.volume)?);
    }
    if let (Some(laws), false) = (laws, liq.clusters.is_empty()) {
        let topo = laws.pores.topology();
        let immersed = immersed_grains(topo, liq);
        let mut members: Vec<(u64, u32)> = Vec::new();
        for c in &liq.clusters {
            let body = Body::of(c);
            members.clear();
            for &f in &c.faces {
                for e in topo.face_edges(f) {
                    let [a, b] = topo.edges[e as usize];
                    members.push((contact_key(a, b), e));
                }
            }
            members.sort_unstable_by_key(|m| m.0);
            members.dedup_by_key(|m| m.0);
            for m in &members {
                // An immersed bridge (every cell around its edge filled) has no interface.
                if !c.cells.is_empty() && edge_immersed(topo, &body, m.1) {
                    continue;
                }
                let (i, j) = split_key(m.0);
                let v = laws
                    .bridge(world, i as usize, j as usize, c.pressure)?
                    .volume;
                if v > 0.0 {
                    forces.push(pair(i, j, v)?);
                }
            }
            for &f in &c.faces {
                let menisci = 2 - filled_sides(topo, &body, f);
                if menisci == 0 {
                    continue;
                }
                if let Some(mf) = laws.meniscus_forces(world, f, menisci, c.pressure)? {
                    for (g, force) in mf {
                        body_forces.push(BodyForce { particle: g, force });
                    }
                }
            }
            for &cell in &c.cells {
                pore_forces(world, laws, cell, c.pressure, &immersed, &mut body_forces)?;
            }
        }
        forces.sort_by_key(|pf| contact_key(pf.i, pf.j));
        body_forces.sort_by_key(|b| b.particle);
    }
    world.coupling.pair_forces = forces;
    world.coupling.meniscus_forces = body_forces;
    Ok(())
}

/// Whether every cell around edge `e` is a filled cell of `body` (a hull edge never is: gas
/// lies outside the hull).
fn edge_immersed(topo: &Triangulation, body: &Body, e: u32) -> bool {
    if topo.edge_on_hull[e as usize] {
        return false;
    }
    let (a, b) = (
        topo.edge_ring_offsets[e as usize] as usize,
        topo.edge_ring_offsets[e as usize + 1] as usize,
    );
    topo.edge_ring[a..b].iter().all(|&c| body.filled(c))
}

/// Per grain: whether every cell around it is filled (by any cluster; a hull grain never is).
/// Empty when no cluster holds a filled cell.
fn immersed_grains(topo: &Triangulation, liq: &Liquid) -> Vec<bool> {
    if liq.clusters.iter().all(|c| c.cells.is_empty()) {
        return Vec::new();
    }
    let n = topo.num_vertices as usize;
    let mut filled = vec![0u32; n];
    for c in &liq.clusters {
        for &cell in &c.cells {
            for v in topo.cells[cell as usize] {
                filled[v as usize] += 1;
            }
        }
    }
    (0..n)
        .map(|v| {
            let all = topo.vertex_cell_offsets[v + 1] - topo.vertex_cell_offsets[v];
            !topo.vertex_on_hull[v] && filled[v] == all
        })
        .collect()
}

/// The forces of a filled pore body (liquid_model.md §3.3): each grain v of `cell` not fully
/// immersed is pulled towards the cell's centroid by |ΔP|·A_wet,v, with
/// A_wet,v = R_v² Ω_v − Σ_(v,w) (φ_vw / 2π) 2π R_v² (1 − cos δ_vw): the grain's surface inside
/// the cell less the caps its bridges in the cell wet (φ_vw the cell's dihedral angle at edge
/// vw, δ_vw the bridge's filling angle on v at the cluster's pressure), clipped at 0.
pub fn pore_forces(
    world: &World,
    laws: &Laws,
    cell: u32,
    dp: f64,
    immersed: &[bool],
    out: &mut Vec<BodyForce>,
) -> Result<(), BridgeError> {
    let topo = laws.pores.topology();
    let verts = topo.cells[cell as usize];
    let p = &world.particles;
    let d = laws.pores.cell_detail(cell, &p.pos, &p.radius);
    let centroid = verts
        .iter()
        .fold(crate::math::Vec3::zeros(), |s, &v| s + p.pos[v as usize])
        / 4.0;
    // Each edge's filling angles on its two grains, once per edge.
    let mut delta = [[0.0; 2]; 6];
    for (k, [a, b]) in LOCAL_EDGES.iter().enumerate() {
        delta[k] = laws
            .bridge(world, verts[*a] as usize, verts[*b] as usize, dp)?
            .delta;
    }
    for (slot, &v) in verts.iter().enumerate() {
        if immersed.get(v as usize).copied().unwrap_or(false) {
            continue;
        }
        let r = p.radius[v as usize];
        let mut area = r * r * d.solid_angles[slot];
        for (k, [a, b]) in LOCAL_EDGES.iter().enumerate() {
            let on_v = if *a == slot {
                delta[k][0]
            } else if *b == slot {
                delta[k][1]
            } else {
                continue;
            };
            area -= d.dihedral_angles[k] * r * r * (1.0 - crate::math::cos(on_v));
        }
        let to = centroid - p.pos[v as usize];
        let n = to.norm();
        if area <= 0.0 || n <= 0.0 {
            continue;
        }
        out.push(BodyForce {
            particle: v,
            force: to * (-dp * area / n),
        });
    }
    Ok(())
}
