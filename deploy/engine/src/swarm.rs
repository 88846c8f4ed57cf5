//! `swarm-N`: a scenario family generated from N, for runs at any size
//! (`baton run swarm-64`, `baton run swarm-1024 --transport local`).
//!
//! N robots (N ≥ 8) in teams of five, and of four where five does not
//! divide N (8 = 4 + 4, 64 = 4 + 12·5), one team per 2.6 m cell of a
//! square-ish grid. Each team runs robotarium-5's mission in its cell: the
//! paper's relative cyclic pursuit on its cycle, then formation with its
//! first robot leading (a team of five: robotarium-5's fan, which
//! assembles (2,5) and (3,5) first; of four: a 0.35 m square braced by the
//! diagonal (2,4)). The teams' graphs are disjoint, so each team switches
//! on its own (averaging consensus per connected component). The plan is
//! written as plan-file text ([`plan_text`]) and compiled like any other,
//! so `baton world swarm-64` serves it to agents on other hosts as it
//! would a file.

use std::fmt::Write as _;

/// The side of a team's cell (m).
pub const CELL: f64 = 2.6;

/// The smallest N.
pub const SMALLEST: usize = 8;

/// N of a name `swarm-N`; `None` for other names, an error naming the
/// problem for a `swarm-` name with a bad N.
pub fn size_of(name: &str) -> Option<Result<usize, String>> {
    let n = name.strip_prefix("swarm-")?;
    Some(match n.parse::<usize>() {
        Ok(n) if n >= SMALLEST && n != 11 => Ok(n),
        Ok(n) => Err(format!(
            "scenario `{name}`: N must be at least {SMALLEST} and not 11 (teams of 4 and 5), got {n}"
        )),
        Err(_) => Err(format!(
            "scenario `{name}`: `{n}` is not a number of robots (e.g. swarm-8, swarm-64, swarm-1024)"
        )),
    })
}

/// The file name `swarm-N`'s plan is reported under.
pub fn file_of(n: usize) -> String {
    format!("swarm-{n}.toml (generated)")
}

/// The team sizes for N: as many fives as leave a multiple of four.
pub fn team_sizes(n: usize) -> Vec<usize> {
    let fours = (0..5)
        .find(|f| n >= 4 * f && (n - 4 * f).is_multiple_of(5))
        .unwrap_or(0);
    let fives = (n - 4 * fours) / 5;
    std::iter::repeat_n(5, fives)
        .chain(std::iter::repeat_n(4, fours))
        .collect()
}

/// A team's formation: its edges (between member numbers, from 1) and its
/// shape (each member's offset, m).
struct Formation {
    edges: Vec<(usize, usize)>,
    shape: Vec<(f64, f64)>,
}

/// The formation of a team of `size`.
fn formation(size: usize) -> Formation {
    if size == 5 {
        // robotarium-5's fan around member 5, 0.35 m spokes at 60° steps.
        let y = 0.3031088913245535;
        let shape = vec![
            (0.35, 0.0),
            (0.175, y),
            (-0.175, y),
            (-0.35, 0.0),
            (0.0, 0.0),
        ];
        let edges = vec![(1, 2), (2, 3), (3, 4), (4, 5), (5, 1), (2, 5), (3, 5)];
        Formation { edges, shape }
    } else {
        let shape = vec![(0.35, 0.0), (0.35, 0.35), (0.0, 0.35), (0.0, 0.0)];
        let edges = vec![(1, 2), (2, 3), (3, 4), (4, 1), (2, 4)];
        Formation { edges, shape }
    }
}

/// The plan text of `swarm-N` (N accepted by [`size_of`]).
pub fn plan_text(n: usize) -> String {
    let sizes = team_sizes(n);
    let teams = sizes.len();
    let cols = (teams as f64).sqrt().ceil() as usize;
    let rows = teams.div_ceil(cols);
    let (width, height) = (cols as f64 * CELL, rows as f64 * CELL);
    // Cell j's centre, row by row from the south-west corner.
    let centre = |j: usize| {
        let (c, r) = (j % cols, j / cols);
        let x = -width / 2.0 + CELL * (c as f64 + 0.5);
        (x, -height / 2.0 + CELL * (r as f64 + 0.5))
    };
    let firsts: Vec<usize> = (sizes.iter())
        .scan(1, |next, s| {
            let first = *next;
            *next += s;
            Some(first)
        })
        .collect();
    let agents: Vec<String> = (1..=n).map(|i| i.to_string()).collect();
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Generated for `swarm-{n}`: {teams} teams, one per {CELL} m cell.\n\
         [mission]\nname = \"swarm-{n}\"\n\
         description = \"{n} robots in {teams} teams, each running robotarium-5's pursuit and formation in its own cell\"\n\
         agents = [{}]\narena = [{width}, {height}]\ndt = 0.01\nmax_time = 300.0\n\n\
         [framework]\ndelta = 0.6\nsafety_distance = 0.17\nu_max = 0.2\ngamma = 0.5\nrho = 0.5\n\
         collision_gamma = 10.0\nconsensus = \"averaging\"\n\n[teams]",
        agents.join(", ")
    );
    for (j, (&size, &first)) in sizes.iter().zip(&firsts).enumerate() {
        let members: Vec<String> = (first..first + size).map(|i| i.to_string()).collect();
        let _ = writeln!(s, "t{} = [{}]", j + 1, members.join(", "));
    }
    // Each team on robotarium-5's open arc (radius 0.4 m, 55° steps)
    // about its cell's centre.
    let mut at = Vec::with_capacity(n);
    for (j, (&size, &first)) in sizes.iter().zip(&firsts).enumerate() {
        let (cx, cy) = centre(j);
        for k in 0..size {
            let a = (55.0 * k as f64).to_radians();
            at.push(format!(
                "{} = [{:.6}, {:.6}]",
                first + k,
                cx + 0.4 * a.cos(),
                cy + 0.4 * a.sin()
            ));
        }
    }
    let _ = writeln!(
        s,
        "\n[start]\njitter = 0.04\npositions = {{ {} }}",
        at.join(", ")
    );
    let _ = writeln!(s, "\n[[stage]]\nname = \"cyclic-pursuit\"");
    for j in 0..teams {
        let _ = writeln!(
            s,
            "teams.t{} = {{ behavior = \"relative-cyclic-pursuit\", gain = 0.4, min_time = 15.0 }}",
            j + 1
        );
    }
    let _ = writeln!(s, "\n[[stage]]\nname = \"formation-with-leader\"");
    for (j, (&size, &first)) in sizes.iter().zip(&firsts).enumerate() {
        let (cx, cy) = centre(j);
        let Formation { edges, shape } = formation(size);
        let edges: Vec<String> = (edges.iter())
            .map(|&(a, b)| format!("[{}, {}]", first + a - 1, first + b - 1))
            .collect();
        let shape: Vec<String> = (shape.iter().enumerate())
            .map(|(k, (x, y))| format!("{} = [{x}, {y}]", first + k))
            .collect();
        let _ = writeln!(
            s,
            "teams.t{} = {{ behavior = \"formation-with-leader\", leader = {first}, goal = [{:.6}, {cy:.6}], edges = [{}], shape = {{ {} }} }}",
            j + 1,
            cx + 0.9,
            edges.join(", "),
            shape.join(", ")
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_give_n_or_say_what_is_wrong() {
        assert_eq!(size_of("swarm-64"), Some(Ok(64)));
        assert_eq!(size_of("robotarium-5"), None);
        assert!(
            size_of("swarm-7")
                .unwrap()
                .unwrap_err()
                .contains("at least 8")
        );
        assert!(size_of("swarm-11").unwrap().unwrap_err().contains("not 11"));
        assert!(
            size_of("swarm-x")
                .unwrap()
                .unwrap_err()
                .contains("not a number")
        );
    }

    #[test]
    fn teams_of_five_and_four_cover_every_n() {
        for n in (8..=1030).filter(|&n| n != 11) {
            let sizes = team_sizes(n);
            assert_eq!(sizes.iter().sum::<usize>(), n, "{n}");
            assert!(
                sizes.iter().filter(|&&s| s == 4).count() < 5,
                "{n}: {sizes:?}"
            );
        }
        assert_eq!(team_sizes(8), [4, 4]);
        assert_eq!(team_sizes(64).iter().filter(|&&s| s == 5).count(), 12);
    }
}
