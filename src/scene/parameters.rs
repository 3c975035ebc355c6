//! A scene's parameters as written in its file: every key as a dotted path (`tubes[0].
//! curvature_per_mm`, `actuation.sweep.to`) with its value as TOML text, in the file's units.
//! Reports and recordings carry them so that two runs can say which parameters differ.

/// Keys left out: free text (names, descriptions) is not a parameter.
const TEXT_KEYS: [&str; 3] = ["name", "description", "arc_length_origin"];

/// The flattened keys of a scene file's TOML table, sorted by path.
pub fn flatten(table: &toml::Table) -> Vec<(String, String)> {
    let mut out = Vec::new();
    for (k, v) in table {
        if !TEXT_KEYS.contains(&k.as_str()) {
            walk(k, v, &mut out);
        }
    }
    out.sort();
    out
}

fn walk(path: &str, v: &toml::Value, out: &mut Vec<(String, String)>) {
    match v {
        toml::Value::Table(t) => {
            for (k, v) in t {
                walk(&format!("{path}.{k}"), v, out);
            }
        }
        toml::Value::Array(a) if a.iter().any(|x| x.is_table()) => {
            for (i, v) in a.iter().enumerate() {
                walk(&format!("{path}[{i}]"), v, out);
            }
        }
        other => out.push((path.to_string(), other.to_string())),
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn keys_are_dotted_paths_with_the_values_as_written() {
        let t: toml::Table = toml::from_str(
            "name = \"x\"\n[[tubes]]\ncurvature_per_mm = 0.0099\n[actuation]\nalpha_deg = [0.0, 1.5]\nconfigurations = [{ alpha_deg = [2.0] }]\n",
        )
        .unwrap();
        let f = super::flatten(&t);
        assert_eq!(
            f,
            vec![
                ("actuation.alpha_deg".to_string(), "[0.0, 1.5]".to_string()),
                ("actuation.configurations[0].alpha_deg".to_string(), "[2.0]".to_string()),
                ("tubes[0].curvature_per_mm".to_string(), "0.0099".to_string()),
            ]
        );
    }
}
