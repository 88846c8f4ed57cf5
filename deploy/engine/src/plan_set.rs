//! `--set PATH=VALUE`: any field of a plan changed from the command line,
//! for a study of γ, ρ, Δ or a behavior's gain without editing the file.
//!
//! PATH names the field as the plan file nests it, with dots:
//! `framework.gamma`, `mission.dt`, `stage.3.teams.all.speed` (the fourth
//! `[[stage]]`, counted from 0), `start.positions.2`. VALUE is a TOML value
//! (`1.0`, `"min-plus"`, `[0.5, 0.2]`, `{ at = "$target.entrance" }`); a
//! word that is not one is taken as a string (`consensus=averaging`).
//!
//! The plan's text is edited with `toml_edit`, which keeps its comments
//! and layout: a changed value stays on its line, so the plan compiler's
//! errors (`file:line:col`) still point into the file the user has. A field
//! the file leaves at its default is added to its table. The edited text is
//! what the run hashes and serves, so a world started with `--set` serves
//! the changed plan, and a part given the file without the same `--set` is
//! refused for running another plan (docs/deploy.md).

use std::fmt;
use std::str::FromStr;
use toml_edit::{DocumentMut, Item, TableLike, Value};

/// One `--set PATH=VALUE`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PlanSet {
    pub path: String,
    pub value: String,
}

impl FromStr for PlanSet {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, String> {
        let (path, value) = text
            .split_once('=')
            .ok_or_else(|| format!("`{text}`: expected PATH=VALUE, e.g. framework.gamma=1.0"))?;
        let path = path.trim();
        if path.split('.').any(|k| k.trim().is_empty()) {
            return Err(format!("`{text}`: the path `{path}` has an empty part"));
        }
        Ok(PlanSet {
            path: path.to_string(),
            value: value.trim().to_string(),
        })
    }
}

impl fmt::Display for PlanSet {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}={}", self.path, self.value)
    }
}

/// The plan `text` (file `file`) with `sets` applied in order. An error
/// names the `--set` and why it cannot be applied; nothing is applied then.
pub fn apply(file: &str, text: &str, sets: &[PlanSet]) -> Result<String, String> {
    if sets.is_empty() {
        return Ok(text.to_string());
    }
    let mut doc: DocumentMut = text.parse().map_err(|e| format!("{file}: {e}"))?;
    for set in sets {
        let keys: Vec<&str> = set.path.split('.').map(str::trim).collect();
        let value = set
            .value
            .parse::<Value>()
            .unwrap_or_else(|_| Value::from(set.value.as_str()));
        set_in_table(doc.as_table_mut(), &keys, value, "")
            .map_err(|why| format!("--set {set}: {why} (in {file})"))?;
    }
    Ok(doc.to_string())
}

/// `keys` below `table`; `walked` is the path so far, for errors.
fn set_in_table(
    table: &mut dyn TableLike,
    keys: &[&str],
    value: Value,
    walked: &str,
) -> Result<(), String> {
    let (key, rest) = keys.split_first().expect("a path has a key");
    let here = join(walked, key);
    match table.get_mut(key) {
        Some(item) => set_in_item(item, rest, value, &here),
        None if rest.is_empty() => {
            table.insert(key, Item::Value(value));
            Ok(())
        }
        None => Err(format!("the plan has no `{here}`")),
    }
}

fn set_in_item(item: &mut Item, keys: &[&str], value: Value, walked: &str) -> Result<(), String> {
    match item {
        Item::Value(v) => set_in_value(v, keys, value, walked),
        Item::Table(t) if !keys.is_empty() => set_in_table(t, keys, value, walked),
        Item::ArrayOfTables(list) if !keys.is_empty() => {
            let (key, rest) = keys.split_first().expect("checked");
            let len = list.len();
            let i = index(key, len, walked)?;
            let table = list.get_mut(i).expect("index checked");
            if rest.is_empty() {
                return Err(format!("`{walked}.{i}` is a table: name a field in it"));
            }
            set_in_table(table, rest, value, &join(walked, key))
        }
        Item::Table(_) | Item::ArrayOfTables(_) => {
            Err(format!("`{walked}` is a table: name a field in it"))
        }
        Item::None => Err(format!("the plan has no `{walked}`")),
    }
}

fn set_in_value(
    current: &mut Value,
    keys: &[&str],
    value: Value,
    walked: &str,
) -> Result<(), String> {
    let Some((key, rest)) = keys.split_first() else {
        // Keep the old value's surrounding spaces and comment.
        let decor = current.decor().clone();
        *current = value;
        *current.decor_mut() = decor;
        return Ok(());
    };
    match current {
        Value::InlineTable(t) => set_in_table(t, keys, value, walked),
        Value::Array(list) => {
            let i = index(key, list.len(), walked)?;
            let item = list.get_mut(i).expect("index checked");
            set_in_value(item, rest, value, &join(walked, key))
        }
        _ => Err(format!("`{walked}` is a single value, it has no `{key}`")),
    }
}

fn index(key: &str, len: usize, walked: &str) -> Result<usize, String> {
    let i: usize = key.parse().map_err(|_| {
        format!("`{walked}` is a list of {len}: give an index 0..{len}, not `{key}`")
    })?;
    if i >= len {
        return Err(format!("`{walked}` has {len} entries, there is no {i}"));
    }
    Ok(i)
}

fn join(walked: &str, key: &str) -> String {
    if walked.is_empty() {
        key.to_string()
    } else {
        format!("{walked}.{key}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const PLAN: &str = r#"[mission]
name = "demo"   # a comment
dt = 0.02

[framework]
gamma = 0.5     # ᾱ's gain

[[stage]]
name = "one"
teams.all = { behavior = "hold", dwell = 1.0 }

[[stage]]
name = "two"
teams.all = { behavior = "go-to-goal", goals = { 1 = [0.0, 1.0] } }
"#;

    fn set(s: &str) -> PlanSet {
        s.parse().unwrap()
    }

    #[test]
    fn values_change_in_place_and_keep_their_line_and_comment() {
        let out = apply("demo.toml", PLAN, &[set("framework.gamma=1.25")]).unwrap();
        let line = out.lines().position(|l| l.contains("gamma")).unwrap();
        assert_eq!(
            line,
            PLAN.lines().position(|l| l.contains("gamma")).unwrap()
        );
        assert!(out.contains("gamma = 1.25     # ᾱ's gain"), "{out}");
        assert_eq!(out.lines().count(), PLAN.lines().count());
    }

    #[test]
    fn stages_inline_tables_and_lists_are_reached_by_index_and_key() {
        let out = apply(
            "demo.toml",
            PLAN,
            &[
                set("stage.0.teams.all.dwell=2.5"),
                set("stage.1.teams.all.goals.1.1=3.0"),
                set("framework.consensus=averaging"),
            ],
        )
        .unwrap();
        let doc: toml::Table = out.parse().unwrap();
        let stage = doc["stage"].as_array().unwrap();
        assert_eq!(stage[0]["teams"]["all"]["dwell"].as_float(), Some(2.5));
        assert_eq!(
            stage[1]["teams"]["all"]["goals"]["1"].as_array().unwrap()[1].as_float(),
            Some(3.0)
        );
        // A word is a string; a field left at its default is added.
        assert_eq!(doc["framework"]["consensus"].as_str(), Some("averaging"));
    }

    #[test]
    fn bad_paths_are_refused_naming_the_set_and_the_place() {
        let err = |s: &str| apply("demo.toml", PLAN, &[set(s)]).unwrap_err();
        let e = err("stage.5.name=x");
        assert!(
            e.contains("--set stage.5.name=x") && e.contains("2 entries"),
            "{e}"
        );
        let e = err("stage.first.name=x");
        assert!(e.contains("give an index"), "{e}");
        let e = err("framework=1");
        assert!(e.contains("`framework` is a table"), "{e}");
        let e = err("mission.dt.x=1");
        assert!(e.contains("`mission.dt` is a single value"), "{e}");
        let e = err("nowhere.gamma=1");
        assert!(e.contains("no `nowhere`") && e.contains("demo.toml"), "{e}");
        assert!(
            "gamma"
                .parse::<PlanSet>()
                .unwrap_err()
                .contains("PATH=VALUE")
        );
        assert!(
            "a..b=1"
                .parse::<PlanSet>()
                .unwrap_err()
                .contains("empty part")
        );
    }
}
