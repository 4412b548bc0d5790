//! A checksum of a world's grain state, for golden trajectories: equal
//! checksums mean (up to a 64-bit hash collision) bit-identical states.

use crate::engine::world::World;

/// FNV-1a (64 bit) over the bits of X, Y, θ, V_x, V_y and ω of every grain,
/// field by field, each in grain-id order (so a renumbering alone changes
/// nothing).
pub fn state(world: &World) -> u64 {
    let g = &world.grains;
    let id = &world.numbering().grain_id;
    let mut by_id = Vec::new();
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for field in [&g.x, &g.y, &g.theta, &g.vx, &g.vy, &g.omega] {
        crate::engine::numbering::by_id(id, field, &mut by_id);
        for v in &by_id {
            for byte in v.to_bits().to_le_bytes() {
                hash ^= u64::from(byte);
                hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
            }
        }
    }
    hash
}
