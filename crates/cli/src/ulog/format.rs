//! ULog message formats: a topic's field list, its payload size and its 'F' format string,
//! all known before the first sample is written.

/// A message format: a uORB name and its fields (`type name` pairs, in payload order). The types
/// are ULog's (`uint8_t` … `uint64_t`, `int8_t` … `int64_t`, `float`, `double`, `bool`, `char`,
/// arrays `type[n]`) or the name of another [`Format`] (a nested type, e.g. `esc_report[8]`).
#[derive(Clone, Copy, Debug)]
pub struct Format {
    /// uORB message name, e.g. `vehicle_attitude`.
    pub name: &'static str,
    /// `(type, field name)` pairs in payload order.
    pub fields: &'static [(&'static str, &'static str)],
}

/// Size in bytes of a ULog base type, or `None` if it is not one.
fn base_size(base: &str) -> Option<usize> {
    Some(match base {
        "int8_t" | "uint8_t" | "bool" | "char" => 1,
        "int16_t" | "uint16_t" => 2,
        "int32_t" | "uint32_t" | "float" => 4,
        "int64_t" | "uint64_t" | "double" => 8,
        _ => return None,
    })
}

/// Splits `type[n]` into (`type`, n); a plain type is (`type`, 1).
fn split_array(t: &str) -> (&str, usize) {
    match t.find('[') {
        Some(i) if t.ends_with(']') => (&t[..i], t[i + 1..t.len() - 1].parse().unwrap_or(0)),
        _ => (t, 1),
    }
}

impl Format {
    /// Payload size in bytes, nested types looked up in `nested`. An unknown type counts 0 (the
    /// unit tests check that every topic's types are known).
    pub fn size(&self, nested: &[Format]) -> usize {
        self.fields
            .iter()
            .map(|(ty, _)| type_size(ty, nested))
            .sum()
    }

    /// The 'F' message body: `name:type field;type field;…`.
    pub fn spec(&self) -> String {
        let mut s = String::with_capacity(32 + 24 * self.fields.len());
        s.push_str(self.name);
        s.push(':');
        for (ty, name) in self.fields {
            s.push_str(ty);
            s.push(' ');
            s.push_str(name);
            s.push(';');
        }
        s
    }

    /// Byte offset of field `name` in the payload (after the 2-byte msg_id of a 'D' message),
    /// for tests and readers.
    pub fn offset_of(&self, name: &str, nested: &[Format]) -> Option<usize> {
        let mut off = 0;
        for (ty, n) in self.fields {
            if *n == name {
                return Some(off);
            }
            off += type_size(ty, nested);
        }
        None
    }
}

/// Size in bytes of a field type (base, array or nested), nested formats looked up in `nested`;
/// 0 if unknown.
pub fn type_size(t: &str, nested: &[Format]) -> usize {
    let (base, n) = split_array(t);
    let one = base_size(base).unwrap_or_else(|| {
        nested
            .iter()
            .find(|f| f.name == base)
            .map_or(0, |f| f.size(nested))
    });
    one * n
}

/// Whether every field type of `f` is a base type or a format of `nested`.
pub fn types_known(f: &Format, nested: &[Format]) -> bool {
    f.fields.iter().all(|(ty, _)| {
        let (base, n) = split_array(ty);
        n > 0 && (base_size(base).is_some() || nested.iter().any(|g| g.name == base))
    })
}
