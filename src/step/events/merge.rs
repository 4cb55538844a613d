//! The merge of an imbibition (i1 fills a throat; i2, i3, i4 fill a pore body): the clusters
//! and isolated bridges the new liquid element touches become one cluster, holding their
//! summed volume. One merged cluster keeps its id and slot (it grows); a cluster born of
//! isolated bridges only, or a merger of several clusters, gets a new id, with a link from
//! every parent.

use super::owners::NONE;
use super::State;
use crate::world::{split_key, Cluster};

/// Clusters `merge` (indices) and isolated bridges `absorb` (indices) become `grown` (its id
/// is assigned here); `edges` are the network edges whose isolated bridges it absorbs. Dead
/// clusters are emptied (dropped when the sweep ends); the owners are kept current. Returns
/// the slot of the grown cluster and the ids of its parents.
pub fn merge(
    st: &mut State,
    merge: &[u32],
    absorb: &[u32],
    edges: &[u32],
    grown: Cluster,
) -> (usize, Vec<u64>) {
    for &m in absorb {
        let (i, j) = split_key(st.liq.bridges[m as usize].key);
        st.adj.kill(m as usize, i as usize, j as usize);
        st.liq.bridges[m as usize].volume = 0.0;
    }
    for &e in edges {
        st.owners.edge_bridge[e as usize] = NONE;
    }
    let keep = (merge.len() == 1).then(|| merge[0] as usize);
    let mut parents = Vec::with_capacity(merge.len() + absorb.len());
    for &k in merge {
        let c = &mut st.liq.clusters[k as usize];
        parents.push(c.id);
        if Some(k as usize) != keep {
            c.faces.clear();
            c.cells.clear();
            c.volume = 0.0;
        }
    }
    for &m in absorb {
        parents.push(st.liq.bridges[m as usize].id);
    }
    let slot = match keep {
        Some(k) => {
            let id = st.liq.clusters[k].id;
            st.liq.clusters[k] = Cluster { id, ..grown };
            k
        }
        None => {
            let id = st.liq.new_structure_id();
            st.liq.clusters.push(Cluster { id, ..grown });
            st.liq.clusters.len() - 1
        }
    };
    let c = &st.liq.clusters[slot];
    st.owners.mark(&c.faces, &c.cells, slot as u32);
    (slot, parents)
}
