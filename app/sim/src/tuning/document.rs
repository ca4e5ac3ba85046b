//! The vehicle file as a `toml_edit` document: where each coefficient sits, its number as
//! written, the comment of its line, and writing new values in place so that every other byte of
//! the file (comments, order, spacing, number formats) stays as it was.

use toml_edit::{DocumentMut, Item, Value};

/// One step of the path to a value: a table key or an array index.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(super) enum Seg {
    /// A key of a table or inline table.
    Key(String),
    /// An element of an array or an array of tables.
    Index(usize),
}

/// The path from the top of the file to one number: `fins[2].lift.area_m2` is
/// `[Key("fins"), Index(2), Key("lift"), Key("area_m2")]`.
pub(super) type Slot = Vec<Seg>;

/// A path from keys.
pub(super) fn slot(keys: &[&str]) -> Slot {
    keys.iter().map(|k| Seg::Key((*k).to_string())).collect()
}

/// The dotted name of `slot`, as the crate's errors name fields ([`crate::error::Fields`]):
/// keys joined by `.`, indices as `[i]`, keys that are not bare TOML keys in double quotes
/// (`hydro.Y."u*v"`, `mass.cg_m[2]`, `fins[2].lift.area_m2`).
pub(super) fn dotted(slot: &[Seg]) -> String {
    let mut out = String::new();
    for seg in slot {
        match seg {
            Seg::Key(k) => {
                if !out.is_empty() {
                    out.push('.');
                }
                let bare = !k.is_empty()
                    && k.chars()
                        .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
                if bare {
                    out.push_str(k);
                } else {
                    out.push('"');
                    out.push_str(k);
                    out.push('"');
                }
            }
            Seg::Index(i) => out.push_str(&format!("[{i}]")),
        }
    }
    out
}

fn step<'a>(item: &'a Item, seg: &Seg) -> Option<&'a Item> {
    match seg {
        Seg::Key(k) => item.as_table_like()?.get(k),
        Seg::Index(i) => item.get(*i),
    }
}

fn step_mut<'a>(item: &'a mut Item, seg: &Seg) -> Option<&'a mut Item> {
    match seg {
        Seg::Key(k) => item.as_table_like_mut()?.get_mut(k),
        Seg::Index(i) => item.get_mut(*i),
    }
}

/// The item at `slot`, if the file has it.
pub(super) fn find<'a>(doc: &'a DocumentMut, slot: &[Seg]) -> Option<&'a Item> {
    slot.iter().try_fold(doc.as_item(), step)
}

fn find_mut<'a>(doc: &'a mut DocumentMut, slot: &[Seg]) -> Option<&'a mut Item> {
    slot.iter().try_fold(doc.as_item_mut(), step_mut)
}

/// The number at `item` and its text as written (`-1.0e-1`, `53400`), if it is one.
pub(super) fn number(item: &Item) -> Option<(f64, String)> {
    match item.as_value()? {
        Value::Float(f) => Some((*f.value(), f.display_repr().into_owned())),
        Value::Integer(i) => Some((*i.value() as f64, i.display_repr().into_owned())),
        _ => None,
    }
}

/// The entries of the table at `slot`, in file order: `(key, item)`.
pub(super) fn entries<'a>(doc: &'a DocumentMut, slot: &[Seg]) -> Vec<(&'a str, &'a Item)> {
    find(doc, slot)
        .and_then(Item::as_table_like)
        .map(|t| t.iter().collect())
        .unwrap_or_default()
}

/// How many leading segments of `slot` name the value that owns its line: the first plain
/// value on the path (`mass.cg_m` for `mass.cg_m[2]`; the whole path for `hydro.Y."u*v"`). Its
/// decor's suffix holds the line's trailing comment.
fn owner_len(doc: &DocumentMut, slot: &[Seg]) -> usize {
    let mut item = doc.as_item();
    for (d, seg) in slot.iter().enumerate() {
        match step(item, seg) {
            Some(next) if next.is_value() => return d + 1,
            Some(next) => item = next,
            None => break,
        }
    }
    slot.len()
}

/// The trailing comment of the line `slot` is on, without `#` and surrounding spaces; empty
/// when there is none.
pub(super) fn line_comment(doc: &DocumentMut, slot: &[Seg]) -> String {
    let owner = &slot[..owner_len(doc, slot)];
    find(doc, owner)
        .and_then(Item::as_value)
        .and_then(|v| v.decor().suffix())
        .and_then(|s| s.as_str())
        .and_then(|s| s.split_once('#'))
        .map(|(_, c)| c.trim().to_string())
        .unwrap_or_default()
}

/// `value` written so that it reads back as exactly the same f64, in the style of `like` (the
/// number it replaces): exponent notation (`-1.2e-1`) when `like` has an exponent, otherwise
/// Rust's shortest round-trip form (`0.1`, `53400.5`, `1e-7`). Both are valid TOML floats for
/// every finite value.
pub(super) fn float_repr(value: f64, like: &str) -> String {
    if like.contains(['e', 'E']) {
        format!("{value:e}")
    } else {
        format!("{value:?}")
    }
}

/// One changed number for [`write`].
pub(super) struct Change<'a> {
    /// Where it is.
    pub slot: &'a [Seg],
    /// The new value.
    pub value: f64,
    /// The base value as written in the file.
    pub base_repr: &'a str,
}

/// A note safe for a TOML comment: one line, no control characters.
fn comment_safe(note: &str) -> String {
    note.chars()
        .map(|c| if c.is_control() { ' ' } else { c })
        .collect::<String>()
        .trim()
        .to_string()
}

/// Writes each change in place (its number in the style of the one it replaces, the value's
/// spacing kept) and, when `annotate`, adds to the comment of each changed line
/// `tuned from <base as written>, <note>` (several changes on one line, such as two elements
/// of `cg_m`, share one comment: `tuned [0] from 0.0, [2] from 0.061`).
pub(super) fn write(
    doc: &mut DocumentMut,
    changes: &[Change],
    annotate: bool,
    note: &str,
) -> Result<(), String> {
    // Line owners in order of first appearance, each with its changes' descriptions.
    let mut lines: Vec<(Slot, Vec<String>)> = Vec::new();
    for c in changes {
        let owner: Slot = c.slot[..owner_len(doc, c.slot)].to_vec();
        let item = find_mut(doc, c.slot)
            .ok_or_else(|| format!("{} is not in the file", dotted(c.slot)))?;
        let old = item
            .as_value_mut()
            .ok_or_else(|| format!("{} is not a number", dotted(c.slot)))?;
        let like = match &*old {
            Value::Float(f) => f.display_repr().into_owned(),
            Value::Integer(i) => i.display_repr().into_owned(),
            _ => return Err(format!("{} is not a number", dotted(c.slot))),
        };
        let mut new: Value = float_repr(c.value, &like)
            .parse()
            .map_err(|e| format!("{}: cannot write {}: {e}", dotted(c.slot), c.value))?;
        *new.decor_mut() = old.decor().clone();
        *old = new;
        let rel = dotted(&c.slot[owner.len()..]);
        let what = if rel.is_empty() {
            format!("from {}", c.base_repr)
        } else {
            format!("{rel} from {}", c.base_repr)
        };
        match lines.iter_mut().find(|(o, _)| *o == owner) {
            Some((_, w)) => w.push(what),
            None => lines.push((owner, vec![what])),
        }
    }
    if !annotate {
        return Ok(());
    }
    let note = comment_safe(note);
    for (owner, whats) in lines {
        let Some(value) = find_mut(doc, &owner).and_then(Item::as_value_mut) else {
            continue;
        };
        let old = value
            .decor()
            .suffix()
            .and_then(|s| s.as_str())
            .unwrap_or("")
            .to_string();
        let mut tuned = format!("tuned {}", whats.join(", "));
        if !note.is_empty() {
            tuned = format!("{tuned}, {note}");
        }
        let suffix = if old.contains('#') {
            format!("{}; {tuned}", old.trim_end())
        } else {
            format!(" # {tuned}")
        };
        value.decor_mut().set_suffix(suffix);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = "\
# a vehicle
[mass]
mass_kg = 5443.4   # W / g
cg_m = [0.0, 0.0, 0.061]

[hydro.Y]
\"u*v\" = -1.0e-1               # Yv
\"u*r\" = 3.0e-2

[[fins]]
name = \"rudder\"
lift = { area_m2 = 0.01, lift_slope_per_rad = 3 }
";

    fn doc() -> DocumentMut {
        TEXT.parse().unwrap()
    }

    #[test]
    fn finds_numbers_as_written_and_their_comments() {
        let d = doc();
        let yv = slot(&["hydro", "Y", "u*v"]);
        assert_eq!(
            number(find(&d, &yv).unwrap()),
            Some((-0.1, "-1.0e-1".to_string()))
        );
        assert_eq!(line_comment(&d, &yv), "Yv");
        let zg = [slot(&["mass", "cg_m"]), vec![Seg::Index(2)]].concat();
        assert_eq!(number(find(&d, &zg).unwrap()).unwrap().0, 0.061);
        assert_eq!(line_comment(&d, &zg), "");
        let cla = [
            slot(&["fins"]),
            vec![Seg::Index(0)],
            slot(&["lift", "lift_slope_per_rad"]),
        ]
        .concat();
        assert_eq!(
            number(find(&d, &cla).unwrap()),
            Some((3.0, "3".to_string()))
        );
        assert_eq!(dotted(&cla), "fins[0].lift.lift_slope_per_rad");
        assert_eq!(dotted(&yv), "hydro.Y.\"u*v\"");
        assert_eq!(dotted(&zg), "mass.cg_m[2]");
        assert!(find(&d, &slot(&["mass", "ixx_kgm2"])).is_none());
        let keys: Vec<&str> = entries(&d, &slot(&["hydro", "Y"]))
            .iter()
            .map(|(k, _)| *k)
            .collect();
        assert_eq!(keys, ["u*v", "u*r"], "file order");
    }

    #[test]
    fn unchanged_document_prints_as_read() {
        assert_eq!(doc().to_string(), TEXT);
    }

    #[test]
    fn writes_in_place_keeping_every_other_byte_and_annotates_the_line() {
        let mut d = doc();
        let yv = slot(&["hydro", "Y", "u*v"]);
        let zg = [slot(&["mass", "cg_m"]), vec![Seg::Index(2)]].concat();
        let zx = [slot(&["mass", "cg_m"]), vec![Seg::Index(0)]].concat();
        let cla = [
            slot(&["fins"]),
            vec![Seg::Index(0)],
            slot(&["lift", "lift_slope_per_rad"]),
        ]
        .concat();
        let changes = [
            Change {
                slot: &yv,
                value: -0.12,
                base_repr: "-1.0e-1",
            },
            Change {
                slot: &zg,
                value: 0.1,
                base_repr: "0.061",
            },
            Change {
                slot: &zx,
                value: -0.0,
                base_repr: "0.0",
            },
            Change {
                slot: &cla,
                value: 2.5,
                base_repr: "3",
            },
        ];
        write(&mut d, &changes, true, "12:00:05\nsecond line").unwrap();
        let out = d.to_string();
        let expect = TEXT
            .replace(
                "\"u*v\" = -1.0e-1               # Yv",
                "\"u*v\" = -1.2e-1               # Yv; tuned from -1.0e-1, 12:00:05 second line",
            )
            .replace(
                "cg_m = [0.0, 0.0, 0.061]",
                "cg_m = [-0.0, 0.0, 0.1] # tuned [2] from 0.061, [0] from 0.0, 12:00:05 second line",
            )
            .replace(
                "lift = { area_m2 = 0.01, lift_slope_per_rad = 3 }",
                "lift = { area_m2 = 0.01, lift_slope_per_rad = 2.5 } # tuned lift_slope_per_rad from 3, 12:00:05 second line",
            );
        assert_eq!(out, expect);
        let back: DocumentMut = out.parse().unwrap();
        assert_eq!(number(find(&back, &zg).unwrap()).unwrap().0, 0.1);
        assert!(number(find(&back, &zx).unwrap())
            .unwrap()
            .0
            .is_sign_negative());
    }

    #[test]
    fn float_repr_round_trips_through_toml() {
        for v in [
            0.1,
            -1.0 / 3.0,
            1e-7,
            2.5e20,
            -0.0,
            5443.425076452599,
            f64::MIN_POSITIVE,
            f64::MAX,
            1.0,
        ] {
            for like in ["0.0", "1.0e-3"] {
                let text = format!("x = {}\n", float_repr(v, like));
                let t: toml::Table = toml::from_str(&text).unwrap();
                let back = t["x"].as_float().unwrap();
                assert_eq!(back.to_bits(), v.to_bits(), "{text}");
            }
        }
    }
}
