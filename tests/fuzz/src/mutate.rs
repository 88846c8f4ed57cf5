//! [`Mutator`]: turns a valid input into a nearby invalid (or odd but
//! valid) one, knowing the input's structure.
//!
//! - CBOR messages are mutated as values (`ciborium::Value`): a node is
//!   replaced by a float that is NaN, ±∞, −0 or huge, an extreme integer,
//!   a value of another type, an empty or long container, a deep nest; a
//!   map key is dropped, duplicated or renamed; then the bytes may be
//!   mutated too.
//! - Text (plans, maps, Zenoh configs, keys) is mutated by lines and
//!   tokens: lines dropped, duplicated or swapped, numbers replaced by
//!   extremes, quotes, brackets and odd characters inserted, truncated.
//! - Bytes: bit flips, interesting bytes, runs inserted, removed or
//!   repeated, truncation, splices with another seed.
//!
//! Every choice comes from one seeded generator (`test_support::rng`), so
//! a run is reproduced by its seed.

use ciborium::Value;
use rand::RngExt;
use test_support::rng::ChaCha8Rng;

/// The mutator and its generator.
pub struct Mutator {
    rng: ChaCha8Rng,
}

const FLOATS: [f64; 9] = [
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    -0.0,
    f64::MAX,
    f64::MIN_POSITIVE,
    1e308,
    -1e-308,
    4.0e9,
];
const INTS: [i128; 7] = [
    0,
    -1,
    i64::MIN as i128,
    i64::MAX as i128,
    u64::MAX as i128,
    u32::MAX as i128 + 1,
    65536,
];
const TOKENS: [&str; 20] = [
    "nan",
    "inf",
    "-inf",
    "1e309",
    "-0",
    "99999999999999999999",
    "\"",
    "'",
    "[",
    "]",
    "{",
    "}",
    "=",
    ",",
    "\n[[stage]]\n",
    "\u{0}",
    "é",
    "\\u{d800}",
    "#",
    "..",
];

impl Mutator {
    pub fn new(seed: u64) -> Self {
        Mutator {
            rng: test_support::rng::seeded(seed),
        }
    }

    fn below(&mut self, n: usize) -> usize {
        if n == 0 {
            0
        } else {
            self.rng.random_range(0..n)
        }
    }

    /// A mutated CBOR encoding of `seed`.
    pub fn cbor(&mut self, seed: &Value) -> Vec<u8> {
        let mut v = seed.clone();
        for _ in 0..=self.below(3) {
            let count = count_nodes(&v);
            let target = self.below(count);
            let mut seen = 0;
            self.mutate_node(&mut v, target, &mut seen, 0);
        }
        let mut bytes = Vec::new();
        // Any `Value` encodes.
        ciborium::into_writer(&v, &mut bytes).expect("a CBOR value encodes");
        if self.below(4) == 0 {
            bytes = self.bytes(&bytes, &[]);
        }
        bytes
    }

    fn mutate_node(&mut self, v: &mut Value, target: usize, seen: &mut usize, depth: usize) {
        if *seen == target {
            *v = self.replacement(v, depth);
            *seen += 1;
            return;
        }
        *seen += 1;
        match v {
            Value::Array(items) => {
                for item in items.iter_mut() {
                    self.mutate_node(item, target, seen, depth + 1);
                }
            }
            Value::Map(entries) => {
                if *seen <= target && self.below(16) == 0 && !entries.is_empty() {
                    let i = self.below(entries.len());
                    match self.below(3) {
                        0 => {
                            entries.remove(i);
                        }
                        1 => {
                            let e = entries[i].clone();
                            entries.push(e);
                        }
                        _ => entries[i].0 = Value::Text("unknown_field".into()),
                    }
                    return;
                }
                for (_, item) in entries.iter_mut() {
                    self.mutate_node(item, target, seen, depth + 1);
                }
            }
            Value::Tag(_, inner) => self.mutate_node(inner, target, seen, depth + 1),
            _ => {}
        }
    }

    fn replacement(&mut self, old: &Value, depth: usize) -> Value {
        match self.below(10) {
            0..=2 => Value::Float(FLOATS[self.below(FLOATS.len())]),
            3 | 4 => Value::Integer(
                INTS[self.below(INTS.len())]
                    .clamp(i64::MIN as i128, u64::MAX as i128)
                    .try_into()
                    .unwrap_or(0u64.into()),
            ),
            5 => Value::Text(["", "x", "velocity", "execute", "ünï✓"][self.below(5)].into()),
            6 => Value::Bool(self.below(2) == 0),
            7 => Value::Null,
            8 => {
                // A container of copies: long, or deep (bounded).
                if depth < 40 && self.below(2) == 0 {
                    let mut nest = old.clone();
                    for _ in 0..self.below(80) {
                        nest = Value::Array(vec![nest]);
                    }
                    nest
                } else {
                    Value::Array(vec![old.clone(); self.below(300)])
                }
            }
            _ => Value::Map(vec![(Value::Text("type".into()), old.clone())]),
        }
    }

    /// A byte-level mutation of `seed`, sometimes spliced with one of
    /// `others`.
    pub fn bytes(&mut self, seed: &[u8], others: &[&[u8]]) -> Vec<u8> {
        let mut b = seed.to_vec();
        for _ in 0..=self.below(4) {
            let n = b.len();
            match self.below(8) {
                0 if n > 0 => {
                    let i = self.below(n);
                    b[i] ^= 1 << self.below(8);
                }
                1 if n > 0 => {
                    let i = self.below(n);
                    b[i] = [0x00, 0xff, 0x7f, 0x80, 0xf9, 0xfb, 0xbf, 0x1b][self.below(8)];
                }
                2 => {
                    let i = self.below(n + 1);
                    let run: Vec<u8> = (0..self.below(16)).map(|_| self.rng.random()).collect();
                    b.splice(i..i, run);
                }
                3 if n > 0 => {
                    let i = self.below(n);
                    let j = (i + 1 + self.below(16)).min(n);
                    b.drain(i..j);
                }
                4 if n > 0 => {
                    let i = self.below(n);
                    let j = (i + 1 + self.below(32)).min(n);
                    let run = b[i..j].to_vec();
                    b.splice(
                        j..j,
                        run.into_iter().cycle().take((j - i) * (1 + self.below(8))),
                    );
                }
                5 => b.truncate(self.below(n + 1)),
                6 if !others.is_empty() => {
                    let other = others[self.below(others.len())];
                    let cut = self.below(n + 1);
                    let from = self.below(other.len() + 1);
                    b.truncate(cut);
                    b.extend_from_slice(&other[from..]);
                }
                _ => {}
            }
        }
        b
    }

    /// A text mutation of `seed` by lines and tokens.
    pub fn text(&mut self, seed: &str) -> String {
        let mut lines: Vec<String> = seed.lines().map(str::to_string).collect();
        for _ in 0..=self.below(3) {
            let n = lines.len();
            match self.below(7) {
                0 if n > 0 => {
                    lines.remove(self.below(n));
                }
                1 if n > 0 => {
                    let l = lines[self.below(n)].clone();
                    let at = self.below(n + 1);
                    lines.insert(at, l);
                }
                2 if n > 1 => {
                    let (i, j) = (self.below(n), self.below(n));
                    lines.swap(i, j);
                }
                3 | 4 if n > 0 => {
                    // A number or a word in a line replaced by a token.
                    let i = self.below(n);
                    let token = TOKENS[self.below(TOKENS.len())];
                    lines[i] = replace_a_word(&lines[i], token, self.below(64));
                }
                5 if n > 0 => {
                    let i = self.below(n);
                    let at = floor_char_boundary(&lines[i], self.below(lines[i].len() + 1));
                    let token = TOKENS[self.below(TOKENS.len())];
                    lines[i].insert_str(at, token);
                }
                _ => {
                    let all = lines.join("\n");
                    let cut = floor_char_boundary(&all, self.below(all.len() + 1));
                    lines = all[..cut].lines().map(str::to_string).collect();
                }
            }
        }
        lines.join("\n")
    }
}

fn count_nodes(v: &Value) -> usize {
    1 + match v {
        Value::Array(items) => items.iter().map(count_nodes).sum(),
        Value::Map(entries) => entries.iter().map(|(_, v)| count_nodes(v)).sum(),
        Value::Tag(_, inner) => count_nodes(inner),
        _ => 0,
    }
}

/// `line` with its `pick`-th word (a run of alphanumerics, `.`, `-`, `_`)
/// replaced by `token`, or `token` appended when it has fewer words.
fn replace_a_word(line: &str, token: &str, pick: usize) -> String {
    let is_word = |c: char| c.is_alphanumeric() || matches!(c, '.' | '-' | '_');
    let mut words = Vec::new();
    let mut start = None;
    for (i, c) in line.char_indices() {
        match (is_word(c), start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                words.push(s..i);
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        words.push(s..line.len());
    }
    if words.is_empty() {
        return format!("{line}{token}");
    }
    let r = words[pick % words.len()].clone();
    format!("{}{token}{}", &line[..r.start], &line[r.end..])
}

fn floor_char_boundary(s: &str, mut i: usize) -> usize {
    while !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mutations_change_inputs_and_are_reproducible() {
        let seed = Value::Map(vec![
            (Value::Text("version".into()), Value::Integer(1.into())),
            (Value::Text("time".into()), Value::Float(1.5)),
        ]);
        let (mut a, mut b) = (Mutator::new(7), Mutator::new(7));
        let mut changed = 0;
        let mut original = Vec::new();
        ciborium::into_writer(&seed, &mut original).unwrap();
        for _ in 0..100 {
            let x = a.cbor(&seed);
            assert_eq!(x, b.cbor(&seed), "same seed, same mutation");
            changed += usize::from(x != original);
        }
        assert!(changed > 80, "{changed} of 100 changed");
        let text = "[mission]\nname = \"x\"\ndt = 0.01\n";
        let t: Vec<String> = (0..50).map(|_| a.text(text)).collect();
        assert!(t.iter().filter(|m| m.as_str() != text).count() > 40);
        assert_eq!(replace_a_word("dt = 0.01", "nan", 1), "dt = nan");
    }
}
