//! Where the illumination equation is evaluated: the shading frequency a scene asks for.
//! The shaders that implement each live in the shading stage.

use serde::Deserialize;

/// Where the illumination equation is evaluated. Scene files and the command line name them
/// by the literature's names (`flat`, `gouraud`, `phong`) or by what they are (`face`,
/// `vertex`, `fragment`); [`Frequency::name`] gives the former.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Deserialize)]
pub enum Frequency {
    /// Once per face, at its centroid with the geometric face normal ("flat shading").
    #[serde(rename = "flat", alias = "face")]
    Face,
    /// Once per vertex; colours interpolated across the face (Gouraud 1971).
    #[serde(rename = "gouraud", alias = "vertex")]
    Vertex,
    /// Once per fragment; position and normal interpolated, the normal renormalised (Phong 1975).
    #[serde(rename = "phong", alias = "fragment")]
    Fragment,
    /// Per face, per vertex or per fragment, triangle by triangle, whichever keeps the
    /// estimated error under the budget ([`crate::RenderOptions::max_error`]).
    #[serde(rename = "auto")]
    Auto,
}

impl Frequency {
    /// The three fixed frequencies, cheapest first.
    pub const ALL: [Frequency; 3] = [Frequency::Face, Frequency::Vertex, Frequency::Fragment];

    /// The name used in output (CSV, JSON, file names): `flat`, `gouraud`, `phong` or `auto`.
    pub fn name(self) -> &'static str {
        match self {
            Frequency::Face => "flat",
            Frequency::Vertex => "gouraud",
            Frequency::Fragment => "phong",
            Frequency::Auto => "auto",
        }
    }
}

impl std::str::FromStr for Frequency {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "flat" | "face" => Ok(Frequency::Face),
            "gouraud" | "vertex" => Ok(Frequency::Vertex),
            "phong" | "fragment" => Ok(Frequency::Fragment),
            "auto" => Ok(Frequency::Auto),
            _ => Err(format!(
                "unknown shading frequency {s:?} (flat|face, gouraud|vertex, phong|fragment, auto)"
            )),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_names_parse_and_output_keeps_the_classic_one() {
        for (classic, plain, f) in [
            ("flat", "face", Frequency::Face),
            ("gouraud", "vertex", Frequency::Vertex),
            ("phong", "fragment", Frequency::Fragment),
        ] {
            assert_eq!(classic.parse::<Frequency>().unwrap(), f);
            assert_eq!(plain.parse::<Frequency>().unwrap(), f);
            assert_eq!(f.name(), classic);
        }
        assert!("per-pixel".parse::<Frequency>().is_err());
    }
}
