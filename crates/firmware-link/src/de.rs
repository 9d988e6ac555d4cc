//! A serde deserializer that reads the postcard wire format (postcard specification 1.0), the
//! counterpart of [`crate::ser`]: it accepts exactly what `postcard::take_from_bytes` accepts
//! and gives the same values (`tests/fuzz.rs` compares the two, on valid and corrupted input).
//!
//! A malformed input (end of data, an over-long varint, a `bool` or `Option` tag other than 0
//! or 1) is recorded in a flag instead of returned as an error, and reading goes on with zeros:
//! a read cannot fail, so a message's fields decode as a straight sequence of reads, with no
//! error branch after each (about 0.7 KB of the firmware). [`from_bytes`] reports the flag. An
//! unknown enum variant is still an error, raised by the type's own visitor.

use core::fmt;
use serde::de::{self, DeserializeOwned, DeserializeSeed, IntoDeserializer, Visitor};

/// Why deserialising stopped: the input is not a message of the type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct DeError;

impl fmt::Display for DeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("malformed message")
    }
}

impl de::StdError for DeError {}

impl de::Error for DeError {
    fn custom<T: fmt::Display>(_msg: T) -> Self {
        DeError
    }
}

/// Deserialises a `T` from the start of `bytes`; returns it and the number of bytes it took.
pub(crate) fn from_bytes<T: DeserializeOwned>(bytes: &[u8]) -> Result<(T, usize), DeError> {
    let mut r = Reader {
        bytes,
        pos: 0,
        bad: false,
    };
    let value = T::deserialize(&mut r)?;
    if r.bad {
        return Err(DeError);
    }
    Ok((value, r.pos))
}

/// The input, how much of it is read, and whether it was malformed.
pub(crate) struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
    bad: bool,
}

impl Reader<'_> {
    /// The next byte, or 0 past the end (noted as malformed).
    fn byte(&mut self) -> u8 {
        match self.bytes.get(self.pos) {
            Some(&b) => {
                self.pos += 1;
                b
            }
            None => {
                self.bad = true;
                0
            }
        }
    }

    /// A LEB128 varint of at most `max_bytes` bytes whose last byte is at most `max_last`
    /// (postcard: 3 and 0x03 for a `u16`, 5 and 0x0F for a `u32`); a longer one is malformed.
    #[inline(never)]
    fn varint(&mut self, max_bytes: u32, max_last: u8) -> u32 {
        let mut out = 0u32;
        for i in 0..max_bytes {
            let b = self.byte();
            out |= u32::from(b & 0x7F) << (7 * i);
            if b & 0x80 == 0 {
                if i == max_bytes - 1 && b > max_last {
                    self.bad = true;
                }
                return out;
            }
        }
        self.bad = true;
        out
    }

    fn u16(&mut self) -> u16 {
        // At most 16 bits: the last of three bytes holds 2.
        self.varint(3, 0x03) as u16
    }

    fn u32(&mut self) -> u32 {
        self.varint(5, 0x0F)
    }

    /// A 0/1 tag (`bool`, `Option`); another value is malformed.
    fn tag(&mut self) -> bool {
        let b = self.byte();
        if b > 1 {
            self.bad = true;
        }
        b == 1
    }

    #[inline(never)]
    fn f32(&mut self) -> f32 {
        let mut b = [0u8; 4];
        for x in &mut b {
            *x = self.byte();
        }
        f32::from_le_bytes(b)
    }
}

/// What postcard does not express or this protocol does not use: an error.
macro_rules! unsupported {
    ($($method:ident),*) => {$(
        fn $method<V: Visitor<'de>>(self, _visitor: V) -> Result<V::Value, DeError> {
            Err(DeError)
        }
    )*};
}

impl<'de> de::Deserializer<'de> for &mut Reader<'_> {
    type Error = DeError;

    unsupported!(
        deserialize_any,
        deserialize_i64,
        deserialize_i128,
        deserialize_u64,
        deserialize_u128,
        deserialize_f64,
        deserialize_char,
        deserialize_str,
        deserialize_string,
        deserialize_bytes,
        deserialize_byte_buf,
        deserialize_seq,
        deserialize_map,
        deserialize_identifier,
        deserialize_ignored_any
    );

    fn deserialize_bool<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DeError> {
        let v = self.tag();
        visitor.visit_bool(v)
    }
    fn deserialize_i8<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DeError> {
        let v = self.byte() as i8;
        visitor.visit_i8(v)
    }
    fn deserialize_i16<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DeError> {
        let n = self.u16();
        visitor.visit_i16(((n >> 1) as i16) ^ -((n & 1) as i16))
    }
    fn deserialize_i32<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DeError> {
        let n = self.u32();
        visitor.visit_i32(((n >> 1) as i32) ^ -((n & 1) as i32))
    }
    fn deserialize_u8<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DeError> {
        let v = self.byte();
        visitor.visit_u8(v)
    }
    fn deserialize_u16<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DeError> {
        let v = self.u16();
        visitor.visit_u16(v)
    }
    fn deserialize_u32<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DeError> {
        let v = self.u32();
        visitor.visit_u32(v)
    }
    fn deserialize_f32<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DeError> {
        let v = self.f32();
        visitor.visit_f32(v)
    }
    fn deserialize_option<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DeError> {
        if self.tag() {
            visitor.visit_some(self)
        } else {
            visitor.visit_none()
        }
    }
    fn deserialize_unit<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DeError> {
        visitor.visit_unit()
    }
    fn deserialize_unit_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        visitor: V,
    ) -> Result<V::Value, DeError> {
        visitor.visit_unit()
    }
    fn deserialize_newtype_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        visitor: V,
    ) -> Result<V::Value, DeError> {
        visitor.visit_newtype_struct(self)
    }
    fn deserialize_tuple<V: Visitor<'de>>(
        self,
        _len: usize,
        visitor: V,
    ) -> Result<V::Value, DeError> {
        visitor.visit_seq(self)
    }
    fn deserialize_tuple_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        _len: usize,
        visitor: V,
    ) -> Result<V::Value, DeError> {
        visitor.visit_seq(self)
    }
    fn deserialize_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        _fields: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, DeError> {
        visitor.visit_seq(self)
    }
    fn deserialize_enum<V: Visitor<'de>>(
        self,
        _name: &'static str,
        _variants: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, DeError> {
        visitor.visit_enum(self)
    }
}

/// A tuple, a struct or an array: its elements in order, as many as its visitor asks for (the
/// type's own count; postcard writes no length for them).
impl<'de> de::SeqAccess<'de> for &mut Reader<'_> {
    type Error = DeError;

    fn next_element_seed<T: DeserializeSeed<'de>>(
        &mut self,
        seed: T,
    ) -> Result<Option<T::Value>, DeError> {
        seed.deserialize(&mut **self).map(Some)
    }
}

/// An enum: the varint of the variant's index, then its content.
impl<'de> de::EnumAccess<'de> for &mut Reader<'_> {
    type Error = DeError;
    type Variant = Self;

    fn variant_seed<V: DeserializeSeed<'de>>(self, seed: V) -> Result<(V::Value, Self), DeError> {
        let index = self.u32();
        let v = seed.deserialize(index.into_deserializer())?;
        Ok((v, self))
    }
}

impl<'de> de::VariantAccess<'de> for &mut Reader<'_> {
    type Error = DeError;

    fn unit_variant(self) -> Result<(), DeError> {
        Ok(())
    }
    fn newtype_variant_seed<T: DeserializeSeed<'de>>(self, seed: T) -> Result<T::Value, DeError> {
        seed.deserialize(self)
    }
    fn tuple_variant<V: Visitor<'de>>(self, _len: usize, visitor: V) -> Result<V::Value, DeError> {
        visitor.visit_seq(self)
    }
    fn struct_variant<V: Visitor<'de>>(
        self,
        _fields: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, DeError> {
        visitor.visit_seq(self)
    }
}
