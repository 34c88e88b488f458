//! CPU twin of `icp_reduce_partials.wgsl`: lane `l` adds blocks `l, l + 64, ...` in order, then the
//! same lane tree as the GPU.

use super::icp_reduce::{tree_reduce, Lanes};
use crate::kernels::icp_reduce::{IcpSums, SUMS_LANES};

/// The iteration's packed sums from `icp_reduce`'s per-block partials.
pub fn icp_reduce_partials(partials: &[IcpSums]) -> IcpSums {
    let mut lanes = Lanes::zero();
    for (lane, (values, count)) in lanes.values.iter_mut().zip(lanes.counts.iter_mut()).enumerate() {
        for partial in partials.iter().skip(lane).step_by(SUMS_LANES) {
            for (v, p) in values.iter_mut().zip(partial.values()) {
                *v += p;
            }
            *count += partial.count;
        }
    }
    tree_reduce(&mut lanes)
}
