//! The pore-filling criteria as a guard (liquid_model.md §6 i2, i4): after the instability
//! loop, whether some cluster's meniscus touches a foreign bridge of the cell it faces (i2, in
//! the exact 3-D form) or that cell's fourth grain (i4). Either would fill the pore body,
//! which the model does not hold yet, so the step reports it and stops. i3 (two menisci of one
//! cell meet) is not tested separately: for equal radii and one pressure it coincides with i4
//! (brief §6 i3), and it differs only between clusters or for unequal radii.

use super::{Context, Criterion, Imbibition, State};
use crate::geometry::delaunay::NONE as NO_CELL;
use crate::step::liquid::laws::gladkikh2005::{self, Throat};
use crate::step::liquid::laws::BridgeError;

/// The first pore-filling criterion that holds, scanning clusters in order, their faces in
/// order, each face's two sides, i4 before i2 at each.
pub fn first(cx: &Context, st: &State) -> Result<Option<Imbibition>, BridgeError> {
    let Some(laws) = &cx.laws else {
        return Ok(None);
    };
    let topo = laws.pores.topology();
    let p = &cx.world.particles;
    let at = |v: u32| {
        let x = p.pos[v as usize];
        [x.x, x.y, x.z]
    };
    for (k, c) in st.liq.clusters.iter().enumerate() {
        let r_men = laws.r_men(c.pressure);
        for &f in &c.faces {
            let g = topo.faces[f as usize];
            for cell in topo.face_cells[f as usize] {
                if cell == NO_CELL {
                    continue;
                }
                let verts = topo.cells[cell as usize];
                let Some(l) = verts.into_iter().find(|v| !g.contains(v)) else {
                    continue;
                };
                let t = Throat::new(g.map(at), g.map(|v| p.radius[v as usize]), at(l))?;
                let Some(m) = gladkikh2005::meniscus(&t, r_men, cx.liquid.contact_angle)? else {
                    continue;
                };
                let hit = |criterion| {
                    Ok(Some(Imbibition {
                        criterion,
                        face: f,
                        liquid_content: None,
                    }))
                };
                if gladkikh2005::i4_touches(&m, at(l), p.radius[l as usize])? {
                    return hit(Criterion::I4);
                }
                for (vi, &v) in g.iter().enumerate() {
                    let Some(delta) = super::fill::foreign_delta(cx, laws, st, k as u32, v, l)?
                    else {
                        continue;
                    };
                    let u =
                        crate::step::liquid::pressure::direction(cx.world, v as usize, l as usize);
                    if gladkikh2005::i2_touches(&m, vi, [u.x, u.y, u.z], delta)? {
                        return hit(Criterion::I2);
                    }
                }
            }
        }
    }
    Ok(None)
}
