//! Walls (MODEL.md §3): half-planes acting on a disc as a disc of infinite
//! mass and radius at rest, with the grains' contact law. A wall with unit
//! normal n (pointing into the domain) and offset c holds the region
//! n·x ≥ c; a disc of radius r overlaps it by δ = r − (n·x − c).

/// The most walls a world can hold (floor and two side walls, plus one).
pub const MAX_WALLS: usize = 4;

/// A flat wall.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wall {
    pub name: &'static str,
    /// Unit normal pointing into the domain.
    pub normal: [f64; 2],
    /// The wall is the line n·x = offset.
    pub offset: f64,
    /// Removed walls stay listed but exert no force.
    pub active: bool,
}

impl Wall {
    /// The floor y = 0.
    pub fn floor() -> Self {
        Wall {
            name: "floor",
            normal: [0.0, 1.0],
            offset: 0.0,
            active: true,
        }
    }
    /// The side wall x = −half_width.
    pub fn left(half_width: f64) -> Self {
        Wall {
            name: "left wall",
            normal: [1.0, 0.0],
            offset: -half_width,
            active: true,
        }
    }
    /// The side wall x = +half_width.
    pub fn right(half_width: f64) -> Self {
        Wall {
            name: "right wall",
            normal: [-1.0, 0.0],
            offset: -half_width,
            active: true,
        }
    }

    /// Overlap δ of a disc of radius r at (x, y).
    #[inline(always)]
    pub fn overlap(&self, x: f64, y: f64, r: f64) -> f64 {
        r - (self.normal[0] * x + self.normal[1] * y - self.offset)
    }
}
