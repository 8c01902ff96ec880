//! Every face (and line) index of an OBJ checked against the elements it may name before the
//! text reaches tobj. tobj 4 resolves an index `i` to `i − 1` (or, for `i < 0`, to the count
//! read so far plus `i`) and then multiplies it by 3 (positions, normals) or 2 (texture
//! coordinates) in unchecked `usize` arithmetic: a huge index wraps to a small offset, passes
//! its bounds check and indexes out of range (a panic), or overflows first under overflow
//! checks. An index that is in range here is below the file's element count, so tobj's
//! products cannot overflow, and tobj's own checks then hold.

/// The three kinds of element a face vertex `v/vt/vn` refers to, and their plurals.
const KINDS: [&str; 3] = ["vertex", "texcoord", "normal"];
const PLURALS: [&str; 3] = ["vertices", "texture coordinates", "normals"];

/// `Err((line, message))` for the first face or line index that names no element: zero, a
/// relative index reaching before the first element read so far, or an absolute index past
/// the last element of the file (tobj accepts forward references, so the file's totals are
/// the bound). Indices that do not parse as integers are left to tobj's own error.
pub(crate) fn check_face_indices(text: &str) -> Result<(), (usize, String)> {
    let totals = count_elements(text);
    scan_indices(text, |line, k, i, seen| {
        if in_range(i, seen, totals[k]) {
            return Ok(());
        }
        let (count, place) = if i < 0 {
            (seen, "before this line")
        } else {
            (totals[k], "in the file")
        };
        Err((
            line,
            format!(
                "face {} index out of bounds ({i}; {count} {} {place})",
                KINDS[k], PLURALS[k]
            ),
        ))
    })
}

/// The line of the first face index past the elements read before it (where tobj, which
/// checks a face against what it has read, reports one out of bounds).
pub(crate) fn first_index_past_read(text: &str) -> Option<usize> {
    scan_indices(text, |line, _, i, seen| {
        if in_range(i, seen, seen) {
            Ok(())
        } else {
            Err(line)
        }
    })
    .err()
}

/// Calls `visit(line, kind, index, read)` for every integer index of every `f` and `l` line,
/// in order, with `read` the elements of that kind (`v`, `vt`, `vn`: 0, 1, 2) on the lines
/// before; stops at the first `Err`.
fn scan_indices<E>(
    text: &str,
    mut visit: impl FnMut(usize, usize, i128, usize) -> Result<(), E>,
) -> Result<(), E> {
    let mut seen = [0usize; 3];
    for (n, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        match words.next() {
            Some("f") | Some("l") => {
                for vertex in words {
                    for (k, part) in vertex.split('/').enumerate().take(3) {
                        if let Ok(i) = part.parse::<i128>() {
                            visit(n + 1, k, i, seen[k])?;
                        }
                    }
                }
            }
            word => {
                if let Some(k) = element_kind(word) {
                    seen[k] += 1;
                }
            }
        }
    }
    Ok(())
}

/// The element kind a line's first word declares: `v` 0, `vt` 1, `vn` 2.
fn element_kind(word: Option<&str>) -> Option<usize> {
    match word {
        Some("v") => Some(0),
        Some("vt") => Some(1),
        Some("vn") => Some(2),
        _ => None,
    }
}

/// Whether OBJ index `i` names one of `total` elements, `seen` of them read before its line:
/// `1..=total` absolute, `-seen..=-1` relative.
fn in_range(i: i128, seen: usize, total: usize) -> bool {
    if i > 0 {
        i <= total as i128
    } else {
        i < 0 && -i <= seen as i128
    }
}

/// The number of `v`, `vt` and `vn` lines.
fn count_elements(text: &str) -> [usize; 3] {
    let mut counts = [0; 3];
    for line in text.lines() {
        if let Some(k) = element_kind(line.split_whitespace().next()) {
            counts[k] += 1;
        }
    }
    counts
}

#[cfg(test)]
mod tests {
    use super::*;

    const HEAD: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvn 0 0 1\nvn 0 0 1\n";

    #[test]
    fn indices_in_range_pass() {
        for f in [
            "f 1 2 3",
            "f -3 -2 -1",
            "f 1/1/1 2/2/2 3/1/2",
            "f 1//2 2//1 3//1",
            "f 1/-2 2/-1 3/1",
        ] {
            assert_eq!(check_face_indices(&format!("{HEAD}{f}\n")), Ok(()), "{f}");
        }
        // A forward reference to a vertex read later is within the file's totals.
        assert_eq!(
            check_face_indices("f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n"),
            Ok(())
        );
    }

    /// Values around the products' wrap points (usize::MAX / 2, / 3), isize::MIN, ±2³¹ and
    /// zero, for each of v, vt and vn, absolute and relative: each is refused on its line,
    /// naming the element kind.
    #[test]
    fn indices_out_of_range_are_refused_with_line_and_kind() {
        let huge = [
            usize::MAX as i128 / 2,
            usize::MAX as i128 / 2 + 1,
            usize::MAX as i128 / 3,
            usize::MAX as i128 / 3 + 1,
            usize::MAX as i128,
            isize::MIN as i128,
            isize::MAX as i128,
            1 << 31,
            -(1 << 31),
            (1 << 31) - 1,
            0,
            4,
            -4,
        ];
        for (k, kind) in KINDS.iter().enumerate() {
            for &i in &huge {
                let mut parts = ["1", "1", "1"];
                let s = i.to_string();
                parts[k] = &s;
                let f = format!("f {} 2/1/1 3/1/1", parts.join("/"));
                let e = check_face_indices(&format!("{HEAD}{f}\n")).unwrap_err();
                assert_eq!(e.0, 8, "{f}");
                assert!(
                    e.1.starts_with(&format!("face {kind} index out of bounds")),
                    "{f}: {}",
                    e.1
                );
            }
        }
    }

    #[test]
    fn relative_indices_count_only_what_was_read_before() {
        let e = check_face_indices("v 0 0 0\nf -1 -2 -1\nv 1 0 0\n").unwrap_err();
        assert_eq!(e.0, 2);
        assert_eq!(
            e.1,
            "face vertex index out of bounds (-2; 1 vertices before this line)"
        );
    }
}
