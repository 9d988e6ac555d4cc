//! A serde serializer that writes the postcard wire format (postcard specification 1.0) into a
//! fixed buffer with checked writes only. postcard's own serializer indexes a 5-byte varint
//! buffer in a way LLVM does not prove in bounds at `opt-level = "z"`, which left panic
//! branches in the firmware; this one has none, and writes byte for byte what postcard writes
//! (`tests/frame.rs` checks golden bytes, and every round trip decodes with postcard).
//!
//! The format: integers wider than a byte as varints (LEB128, signed ones zigzag-mapped first),
//! floats as little-endian IEEE 754 bytes, `bool` and `u8`/`i8` as one byte, `Option` as a
//! 0/1 tag before the value, enum variants as the varint of their index before their content,
//! sequences, strings and maps with a varint length prefix, structs, tuples and arrays as their
//! fields in order.

use core::fmt;
use serde::ser::{self, Serialize};

/// Why serialising stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum SerError {
    /// The buffer is full.
    Full,
    /// A value the format cannot express (a sequence of unknown length, a custom error).
    Unsupported,
}

impl fmt::Display for SerError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            SerError::Full => "buffer full",
            SerError::Unsupported => "value not expressible",
        })
    }
}

impl ser::StdError for SerError {}

impl ser::Error for SerError {
    fn custom<T: fmt::Display>(_msg: T) -> Self {
        SerError::Unsupported
    }
}

/// Serialises `value` into `buf`; returns the number of bytes written.
pub(crate) fn to_slice<T: Serialize + ?Sized>(
    value: &T,
    buf: &mut [u8],
) -> Result<usize, SerError> {
    let mut w = Writer {
        buf,
        len: 0,
        full: false,
    };
    value.serialize(&mut w)?;
    if w.full {
        return Err(SerError::Full);
    }
    Ok(w.len)
}

/// The output buffer, how much of it is used, and whether a byte did not fit.
pub(crate) struct Writer<'a> {
    buf: &'a mut [u8],
    len: usize,
    full: bool,
}

impl Writer<'_> {
    /// Writes `b`, or notes that the buffer is full; [`to_slice`] reports it at the end. The
    /// overflow is sticky rather than an early return, so that writes cannot fail and the
    /// serialisation of a message compiles to a straight sequence of writes, with no error
    /// branch after each field (about 0.7 KB of the firmware). Out of line: one call per byte
    /// written is smaller than the bounds check inlined at each field.
    #[inline(never)]
    fn push(&mut self, b: u8) -> Result<(), SerError> {
        match self.buf.get_mut(self.len) {
            Some(slot) => {
                *slot = b;
                self.len += 1;
            }
            None => self.full = true,
        }
        Ok(())
    }

    fn extend(&mut self, bytes: &[u8]) -> Result<(), SerError> {
        for &b in bytes {
            self.push(b)?;
        }
        Ok(())
    }

    /// LEB128: seven bits a byte, least significant first, the top bit set on all but the last.
    /// The 32-bit version serves every integer of this protocol without 64-bit arithmetic on a
    /// 32-bit core; the wider ones below are only linked where a message uses them.
    fn varint(&mut self, mut v: u32) -> Result<(), SerError> {
        while v >= 0x80 {
            self.push(v as u8 | 0x80)?;
            v >>= 7;
        }
        self.push(v as u8)
    }

    fn varint64(&mut self, mut v: u64) -> Result<(), SerError> {
        while v >= 0x80 {
            self.push(v as u8 | 0x80)?;
            v >>= 7;
        }
        self.push(v as u8)
    }

    fn varint128(&mut self, mut v: u128) -> Result<(), SerError> {
        while v >= 0x80 {
            self.push(v as u8 | 0x80)?;
            v >>= 7;
        }
        self.push(v as u8)
    }

    /// Zigzag: 0, -1, 1, -2, ... map to 0, 1, 2, 3, ...
    fn signed(&mut self, v: i32) -> Result<(), SerError> {
        self.varint(((v << 1) ^ (v >> 31)) as u32)
    }

    fn len_prefix(&mut self, len: Option<usize>) -> Result<(), SerError> {
        self.varint64(len.ok_or(SerError::Unsupported)? as u64)
    }
}

/// The openers of a tuple variant and a struct variant: the variant's index; the fields follow
/// in order, as in a tuple.
macro_rules! variant_opener {
    ($($method:ident),*) => {$(
        fn $method(
            self,
            _name: &'static str,
            index: u32,
            _variant: &'static str,
            _len: usize,
        ) -> Result<Self, SerError> {
            self.varint(index)?;
            Ok(self)
        }
    )*};
}

impl<'a> ser::Serializer for &mut Writer<'a> {
    type Ok = ();
    type Error = SerError;
    type SerializeSeq = Self;
    type SerializeTuple = Self;
    type SerializeTupleStruct = Self;
    type SerializeTupleVariant = Self;
    type SerializeMap = Self;
    type SerializeStruct = Self;
    type SerializeStructVariant = Self;

    fn serialize_bool(self, v: bool) -> Result<(), SerError> {
        self.push(u8::from(v))
    }
    fn serialize_i8(self, v: i8) -> Result<(), SerError> {
        self.push(v as u8)
    }
    fn serialize_i16(self, v: i16) -> Result<(), SerError> {
        self.signed(v.into())
    }
    fn serialize_i32(self, v: i32) -> Result<(), SerError> {
        self.signed(v)
    }
    fn serialize_i64(self, v: i64) -> Result<(), SerError> {
        self.varint64(((v << 1) ^ (v >> 63)) as u64)
    }
    fn serialize_i128(self, v: i128) -> Result<(), SerError> {
        self.varint128(((v << 1) ^ (v >> 127)) as u128)
    }
    fn serialize_u8(self, v: u8) -> Result<(), SerError> {
        self.push(v)
    }
    fn serialize_u16(self, v: u16) -> Result<(), SerError> {
        self.varint(v.into())
    }
    fn serialize_u32(self, v: u32) -> Result<(), SerError> {
        self.varint(v)
    }
    fn serialize_u64(self, v: u64) -> Result<(), SerError> {
        self.varint64(v)
    }
    fn serialize_u128(self, v: u128) -> Result<(), SerError> {
        self.varint128(v)
    }
    fn serialize_f32(self, v: f32) -> Result<(), SerError> {
        self.extend(&v.to_le_bytes())
    }
    fn serialize_f64(self, v: f64) -> Result<(), SerError> {
        self.extend(&v.to_le_bytes())
    }
    fn serialize_char(self, v: char) -> Result<(), SerError> {
        let mut b = [0u8; 4];
        self.serialize_str(v.encode_utf8(&mut b))
    }
    fn serialize_str(self, v: &str) -> Result<(), SerError> {
        self.serialize_bytes(v.as_bytes())
    }
    fn serialize_bytes(self, v: &[u8]) -> Result<(), SerError> {
        self.len_prefix(Some(v.len()))?;
        self.extend(v)
    }
    fn serialize_none(self) -> Result<(), SerError> {
        self.push(0)
    }
    fn serialize_some<T: Serialize + ?Sized>(self, value: &T) -> Result<(), SerError> {
        self.push(1)?;
        value.serialize(self)
    }
    fn serialize_unit(self) -> Result<(), SerError> {
        Ok(())
    }
    fn serialize_unit_struct(self, _name: &'static str) -> Result<(), SerError> {
        Ok(())
    }
    fn serialize_unit_variant(
        self,
        _name: &'static str,
        index: u32,
        _variant: &'static str,
    ) -> Result<(), SerError> {
        self.varint(index)
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(
        self,
        _name: &'static str,
        value: &T,
    ) -> Result<(), SerError> {
        value.serialize(self)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _name: &'static str,
        index: u32,
        _variant: &'static str,
        value: &T,
    ) -> Result<(), SerError> {
        self.varint(index)?;
        value.serialize(self)
    }
    fn serialize_seq(self, len: Option<usize>) -> Result<Self, SerError> {
        self.len_prefix(len)?;
        Ok(self)
    }
    fn serialize_tuple(self, _len: usize) -> Result<Self, SerError> {
        Ok(self)
    }
    fn serialize_tuple_struct(self, _name: &'static str, _len: usize) -> Result<Self, SerError> {
        Ok(self)
    }
    fn serialize_map(self, len: Option<usize>) -> Result<Self, SerError> {
        self.len_prefix(len)?;
        Ok(self)
    }
    fn serialize_struct(self, _name: &'static str, _len: usize) -> Result<Self, SerError> {
        Ok(self)
    }
    variant_opener!(serialize_tuple_variant, serialize_struct_variant);
    fn collect_str<T: fmt::Display + ?Sized>(self, _value: &T) -> Result<(), SerError> {
        // Would need an allocation or a second pass to know the length first.
        Err(SerError::Unsupported)
    }
}

/// Every compound is its elements in order (the prefixes are written when it opens); a struct's
/// and a struct variant's field names are not written.
macro_rules! compound {
    ($($trait:ident, $method:ident $(, $key:ident: $key_ty:ty)?;)*) => {$(
        impl<'a> ser::$trait for &mut Writer<'a> {
            type Ok = ();
            type Error = SerError;
            fn $method<T: Serialize + ?Sized>(
                &mut self,
                $($key: $key_ty,)?
                value: &T,
            ) -> Result<(), SerError> {
                value.serialize(&mut **self)
            }
            fn end(self) -> Result<(), SerError> {
                Ok(())
            }
        }
    )*};
}

compound! {
    SerializeSeq, serialize_element;
    SerializeTuple, serialize_element;
    SerializeTupleStruct, serialize_field;
    SerializeTupleVariant, serialize_field;
    SerializeStruct, serialize_field, _key: &'static str;
    SerializeStructVariant, serialize_field, _key: &'static str;
}

impl<'a> ser::SerializeMap for &mut Writer<'a> {
    type Ok = ();
    type Error = SerError;
    fn serialize_key<T: Serialize + ?Sized>(&mut self, key: &T) -> Result<(), SerError> {
        key.serialize(&mut **self)
    }
    fn serialize_value<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), SerError> {
        value.serialize(&mut **self)
    }
    fn end(self) -> Result<(), SerError> {
        Ok(())
    }
}
