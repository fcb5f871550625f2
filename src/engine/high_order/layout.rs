//! The particles of formulation 3 and the lines their derivatives run on.
//!
//! The particles are the lattice's (index `iz * nx + ix`), plus one
//! **twin** for each lattice particle on a crack: a horizontal crack lies
//! on a particle row, the row's particles are its lower face and their
//! twins, at the same initial positions (indices from `nx * nz` on), its
//! upper face. Both faces are then ends of lines *on* particles, the only
//! ends the SBP closures of `sbp.rs` have (closures for an end between two
//! particles exist, but measured, they either raise the largest eigenvalue
//! several times or lose accuracy), and the crack has no thickness.
//!
//! **Lines.** Every derivative is taken along a line of particles:
//! - along x1, each lattice row (all its particles, periodic if the
//!   lattice is), and for each crack its **upper line**: the crack row with
//!   the twins in place of the lower face's particles (so the upper face
//!   joins the uncracked material beyond the crack tips, as the lower face
//!   does through the row itself);
//! - along x3, each lattice column cut into segments at its cracks: up to
//!   and including the crack row's particle, then from its twin upwards.
//!
//! Each particle **owns** one line per direction, the one its own
//! derivative uses: the twins their upper lines, every lattice particle
//! its row; each particle owns the column segment it is in. A lattice
//! particle of a crack row beyond the crack tips is also a member of the
//! upper line (its twins' differences reach it), without owning it.

use std::collections::HashMap;

/// A horizontal crack on the lattice: the row it lies on and the columns
/// it cuts (inclusive).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RowCrack {
    pub row: usize,
    pub columns: (usize, usize),
}

/// One line: its particles in order.
#[derive(Debug, Clone, PartialEq)]
pub struct Line {
    pub members: Vec<u32>,
    /// A closed loop (a periodic lattice direction without a crack).
    pub periodic: bool,
    /// 0 along x1, 1 along x3.
    pub dir: usize,
    /// Whether the member at each position owns this line.
    pub owned: Vec<bool>,
}

/// The particles and lines of formulation 3.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    pub nx: usize,
    pub nz: usize,
    /// The lattice particle of each twin (twin k is particle nx nz + k).
    pub twin_of: Vec<u32>,
    pub lines: Vec<Line>,
    /// Each particle's own line along x1 and x3: (line, position).
    pub own: Vec<[(u32, u32); 2]>,
    /// Every line each particle is a member of: `member[member_start[i]
    /// .. member_start[i + 1]]` as (line, position).
    pub member_start: Vec<u32>,
    pub member: Vec<(u32, u32)>,
    /// The pairs (twin, lattice particle) across each crack, in crack
    /// order then column order.
    pub faces: Vec<(u32, u32)>,
}

impl Layout {
    /// The layout of an nx x nz lattice (periodic along x1 / x3) with the
    /// given cracks; an error if they overlap or touch the outer faces.
    pub fn new(
        nx: usize,
        nz: usize,
        periodic: [bool; 2],
        cracks: &[RowCrack],
    ) -> Result<Layout, String> {
        let lattice = nx * nz;
        let mut twin_at: HashMap<(usize, usize), u32> = HashMap::new();
        let mut twin_of = Vec::new();
        let mut faces = Vec::new();
        for c in cracks {
            if c.columns.0 > c.columns.1 || c.columns.1 >= nx {
                return Err(format!("crack columns {:?} outside 0..{nx}", c.columns));
            }
            if !periodic[1] && (c.row == 0 || c.row + 1 >= nz) {
                return Err(format!(
                    "a crack on row {} of {nz}: it must lie inside the body, not on its top or bottom face",
                    c.row
                ));
            }
            for ix in c.columns.0..=c.columns.1 {
                let twin = (lattice + twin_of.len()) as u32;
                if twin_at.insert((c.row, ix), twin).is_some() {
                    return Err(format!(
                        "two cracks cut column {ix} on row {}: cracks on one row must not overlap",
                        c.row
                    ));
                }
                let under = (c.row * nx + ix) as u32;
                twin_of.push(under);
                faces.push((twin, under));
            }
        }
        let n = lattice + twin_of.len();
        let mut lines: Vec<Line> = Vec::new();
        let mut own = vec![[(u32::MAX, 0u32); 2]; n];
        let push = |lines: &mut Vec<Line>, members: Vec<u32>, periodic, dir, owned: Vec<bool>| {
            lines.push(Line {
                members,
                periodic,
                dir,
                owned,
            });
            (lines.len() - 1) as u32
        };
        // Rows: every lattice particle owns its row.
        for iz in 0..nz {
            let members: Vec<u32> = (0..nx).map(|ix| (iz * nx + ix) as u32).collect();
            let l = push(&mut lines, members, periodic[0], 0, vec![true; nx]);
            for ix in 0..nx {
                own[iz * nx + ix][0] = (l, ix as u32);
            }
        }
        // Upper lines: the crack row with the twins in place.
        for c in cracks {
            let members: Vec<u32> = (0..nx)
                .map(|ix| {
                    twin_at
                        .get(&(c.row, ix))
                        .copied()
                        .filter(|_| (c.columns.0..=c.columns.1).contains(&ix))
                        .unwrap_or((c.row * nx + ix) as u32)
                })
                .collect();
            let owned: Vec<bool> = members.iter().map(|&m| m as usize >= lattice).collect();
            let l = push(&mut lines, members.clone(), periodic[0], 0, owned);
            for (p, &m) in members.iter().enumerate() {
                if m as usize >= lattice {
                    own[m as usize][0] = (l, p as u32);
                }
            }
        }
        // Columns, in segments at their cracks.
        for ix in 0..nx {
            let cuts: Vec<usize> = (0..nz)
                .filter(|&iz| twin_at.contains_key(&(iz, ix)))
                .collect();
            let at = |iz: usize| (iz * nx + ix) as u32;
            let mut segments: Vec<(Vec<u32>, bool)> = Vec::new();
            if cuts.is_empty() {
                segments.push(((0..nz).map(at).collect(), periodic[1]));
            } else {
                // Segment k runs from the twin of cut k - 1 (or the bottom)
                // up to the particle of cut k; the last from the last twin
                // to the top (on a periodic column it wraps round to the
                // first cut instead).
                let mut start: Option<u32> = None;
                let mut from = 0;
                let mut first: Vec<u32> = Vec::new();
                for (k, &cz) in cuts.iter().enumerate() {
                    let mut seg: Vec<u32> = start.into_iter().collect();
                    seg.extend((from..=cz).map(at));
                    if k == 0 && periodic[1] {
                        first = seg;
                    } else {
                        segments.push((seg, false));
                    }
                    start = Some(twin_at[&(cz, ix)]);
                    from = cz + 1;
                }
                let mut last: Vec<u32> = start.into_iter().collect();
                last.extend((from..nz).map(at));
                if periodic[1] {
                    // The first cut's segment without its twin start.
                    last.extend(first);
                }
                segments.push((last, false));
            }
            for (members, periodic) in segments {
                let len = members.len();
                let l = push(&mut lines, members.clone(), periodic, 1, vec![true; len]);
                for (p, &m) in members.iter().enumerate() {
                    own[m as usize][1] = (l, p as u32);
                }
            }
        }
        if let Some(i) = own
            .iter()
            .position(|o| o[0].0 == u32::MAX || o[1].0 == u32::MAX)
        {
            return Err(format!("particle {i} is on no line (internal)"));
        }
        let mut lists: Vec<Vec<(u32, u32)>> = vec![Vec::new(); n];
        for (l, line) in lines.iter().enumerate() {
            for (p, &m) in line.members.iter().enumerate() {
                lists[m as usize].push((l as u32, p as u32));
            }
        }
        let mut member_start = Vec::with_capacity(n + 1);
        let mut member = Vec::new();
        member_start.push(0);
        for l in lists {
            member.extend(l);
            member_start.push(member.len() as u32);
        }
        Ok(Layout {
            nx,
            nz,
            twin_of,
            lines,
            own,
            member_start,
            member,
            faces,
        })
    }

    /// All particles, twins included.
    pub fn len(&self) -> usize {
        self.nx * self.nz + self.twin_of.len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The lattice particle at the position of particle i.
    pub fn site(&self, i: usize) -> usize {
        let lattice = self.nx * self.nz;
        if i < lattice {
            i
        } else {
            self.twin_of[i - lattice] as usize
        }
    }

    /// The lines particle i is a member of, with its positions.
    pub fn memberships(&self, i: usize) -> &[(u32, u32)] {
        &self.member[self.member_start[i] as usize..self.member_start[i + 1] as usize]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_crack_splits_its_columns_and_twins_its_row() {
        let crack = RowCrack {
            row: 3,
            columns: (2, 4),
        };
        let lay = Layout::new(8, 7, [false, false], &[crack]).unwrap();
        assert_eq!(lay.len(), 56 + 3);
        assert_eq!(lay.faces, vec![(56, 26), (57, 27), (58, 28)]);
        // Column 3: bottom segment rows 0..=3, top segment twin then 4..6.
        let (l, p) = lay.own[3 * 8 + 3][1];
        let line = &lay.lines[l as usize];
        assert_eq!(line.members, vec![3, 11, 19, 27]);
        assert_eq!(p, 3);
        let (l, p) = lay.own[57][1];
        assert_eq!(lay.lines[l as usize].members, vec![57, 35, 43, 51]);
        assert_eq!(p, 0);
        // The twins' own line along x1: the row with them in place.
        let (l, _) = lay.own[57][0];
        let up = &lay.lines[l as usize];
        assert_eq!(up.members, vec![24, 25, 56, 57, 58, 29, 30, 31]);
        assert_eq!(up.owned.iter().filter(|&&o| o).count(), 3);
        // Particle 25 (row 3, left of the crack) is on its row and the
        // upper line; column 1 is uncut.
        assert_eq!(lay.memberships(25).len(), 3);
        let (l, _) = lay.own[25][1];
        assert_eq!(lay.lines[l as usize].members.len(), 7);
        assert!(Layout::new(8, 7, [false, false], &[RowCrack { row: 0, ..crack }]).is_err());
        assert!(Layout::new(8, 7, [false, false], &[crack, crack]).is_err());
    }

    #[test]
    fn a_periodic_column_with_a_crack_is_one_open_segment() {
        let crack = RowCrack {
            row: 2,
            columns: (0, 0),
        };
        let lay = Layout::new(1, 5, [false, true], &[crack]).unwrap();
        let (l, _) = lay.own[5][1];
        let line = &lay.lines[l as usize];
        assert!(!line.periodic);
        assert_eq!(line.members, vec![5, 3, 4, 0, 1, 2]);
    }
}
