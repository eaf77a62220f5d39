//! The rover domain's grid names: a waypoint `wX-Y` is cell (X, Y) of the map, a PTU heading `hP-T` is
//! pan P and tilt T in degrees. Either number may be negative (`h-175--60` is pan -175, tilt -60): a
//! number's own sign directly follows the letter or the joining `-`.

use core::fmt;

/// A cell of the grid `(x, y)`, or a PTU heading `(pan, tilt)`.
pub type Cell = (i64, i64);

/// A cell's name: `CellName('w', (4, 5))` is `w4-5`, `CellName('h', (-175, 60))` is `h-175-60`.
pub struct CellName(pub char, pub Cell);

impl fmt::Display for CellName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}{}-{}", self.0, self.1.0, self.1.1)
    }
}

/// `w4-5` -> (4, 5); `h35-45` -> (35, 45); `h-175--60` -> (-175, -60). The letter is not checked.
pub fn cell(name: &str) -> Option<Cell> {
    let numbers = name.get(1..)?;
    // The joining `-` is the first one after the first number's first character (its sign or digit).
    let join = numbers.get(1..)?.find('-')? + 1;
    let (a, b) = (numbers.get(..join)?, numbers.get(join + 1..)?);
    Some((a.parse().ok()?, b.parse().ok()?))
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use std::string::ToString;

    #[test]
    fn names_with_negative_numbers_read_back() {
        for c in [(4, 5), (0, 0), (-175, 60), (175, -60), (-175, -60), (12, -3)] {
            let name = CellName('h', c).to_string();
            assert_eq!(cell(&name), Some(c), "{name}");
        }
        assert_eq!(CellName('h', (-175, 60)).to_string(), "h-175-60");
        for bad in ["", "w", "w4", "w4-", "w-4", "w--4", "w4-5-6", "wa-b", "w4 -5"] {
            assert_eq!(cell(bad), None, "{bad}");
        }
    }
}
