//! Colours as scene files and the model constructors take them: linear RGB, given as one
//! number (grey) or an `[r, g, b]` array.

use glam::Vec3;
use serde::de::{self, Deserialize, Deserializer, SeqAccess, Visitor};

/// A colour in a scene file: either one number (grey) or an `[r, g, b]` array.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Colour(pub(crate) Vec3);

impl<'de> Deserialize<'de> for Colour {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(ColourVisitor)
    }
}

struct ColourVisitor;

impl<'de> Visitor<'de> for ColourVisitor {
    type Value = Colour;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a number (grey) or an [r, g, b] array")
    }

    fn visit_f64<E: de::Error>(self, x: f64) -> Result<Colour, E> {
        Ok(Colour(Vec3::splat(x as f32)))
    }

    fn visit_i64<E: de::Error>(self, x: i64) -> Result<Colour, E> {
        Ok(Colour(Vec3::splat(x as f32)))
    }

    fn visit_u64<E: de::Error>(self, x: u64) -> Result<Colour, E> {
        Ok(Colour(Vec3::splat(x as f32)))
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Colour, A::Error> {
        let mut c = [0.0f32; 3];
        for (i, slot) in c.iter_mut().enumerate() {
            *slot = seq
                .next_element()?
                .ok_or_else(|| de::Error::invalid_length(i, &self))?;
        }
        if seq.next_element::<de::IgnoredAny>()?.is_some() {
            return Err(de::Error::invalid_length(4, &self));
        }
        Ok(Colour(Vec3::from_array(c)))
    }
}
