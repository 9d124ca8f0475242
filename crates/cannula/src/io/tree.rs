//! A format-neutral document tree of a TOML or JSON file, keeping the keys' order and
//! refusing duplicate keys. The tree is built as the parser reads (serde), and the value of
//! a key its table does not know ([`Schema`]) is skipped unread, so that a huge unknown
//! array costs no memory here before the walker names the key.

use std::fmt;

use serde::de::{self, DeserializeSeed, Deserializer, IgnoredAny, MapAccess, SeqAccess, Visitor};

#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Node {
    Table(Vec<(String, Node)>),
    Array(Vec<Node>),
    Float(f64),
    Int(i128),
    Str(String),
    Bool(bool),
    Datetime,
    Null,
    /// The value of a key its table does not know, skipped unread (the walker refuses the
    /// key before it would look at the value).
    Skipped,
}

/// The keys the walker knows in the table at a key path (the path's keys from the top,
/// array indices left out; `[]` is the top level), or `None` where every key is kept: the
/// walker's own lists, so that the tree and the walker agree on what is unknown.
pub(crate) type Schema = fn(&[String]) -> Option<Vec<&'static str>>;

/// Builds a [`Node`] at a key path, skipping the values of keys its [`Schema`] does not know.
pub(crate) struct NodeSeed {
    keys: Schema,
    path: Vec<String>,
}

impl NodeSeed {
    /// The seed of a whole document.
    pub(crate) fn root(keys: Schema) -> Self {
        NodeSeed {
            keys,
            path: Vec::new(),
        }
    }

    fn at(&self, key: Option<&str>) -> Self {
        let mut path = self.path.clone();
        path.extend(key.map(str::to_owned));
        NodeSeed {
            keys: self.keys,
            path,
        }
    }
}

impl<'de> DeserializeSeed<'de> for NodeSeed {
    type Value = Node;

    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Node, D::Error> {
        d.deserialize_any(NodeVisitor(self))
    }
}

/// The key under which the toml crate passes date-times through serde.
const TOML_DATETIME_KEY: &str = "$__toml_private_datetime";

struct NodeVisitor(NodeSeed);

impl<'de> Visitor<'de> for NodeVisitor {
    type Value = Node;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a value")
    }
    fn visit_bool<E>(self, v: bool) -> Result<Node, E> {
        Ok(Node::Bool(v))
    }
    fn visit_i64<E>(self, v: i64) -> Result<Node, E> {
        Ok(Node::Int(v.into()))
    }
    fn visit_u64<E>(self, v: u64) -> Result<Node, E> {
        Ok(Node::Int(v.into()))
    }
    fn visit_i128<E>(self, v: i128) -> Result<Node, E> {
        Ok(Node::Int(v))
    }
    fn visit_f64<E>(self, v: f64) -> Result<Node, E> {
        Ok(Node::Float(v))
    }
    fn visit_str<E>(self, v: &str) -> Result<Node, E> {
        Ok(Node::Str(v.to_owned()))
    }
    fn visit_string<E>(self, v: String) -> Result<Node, E> {
        Ok(Node::Str(v))
    }
    fn visit_unit<E>(self) -> Result<Node, E> {
        Ok(Node::Null)
    }
    fn visit_none<E>(self) -> Result<Node, E> {
        Ok(Node::Null)
    }
    fn visit_some<D: Deserializer<'de>>(self, d: D) -> Result<Node, D::Error> {
        self.0.deserialize(d)
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Node, A::Error> {
        let mut v = Vec::new();
        while let Some(x) = seq.next_element_seed(self.0.at(None))? {
            v.push(x);
        }
        Ok(Node::Array(v))
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Node, A::Error> {
        let known = (self.0.keys)(&self.0.path);
        let mut entries: Vec<(String, Node)> = Vec::new();
        while let Some(key) = map.next_key::<String>()? {
            if key == TOML_DATETIME_KEY {
                let _: de::IgnoredAny = map.next_value()?;
                return Ok(Node::Datetime);
            }
            if entries.iter().any(|(k, _)| *k == key) {
                return Err(de::Error::custom(format_args!("duplicate key `{key}`")));
            }
            let value = match &known {
                Some(k) if !k.contains(&key.as_str()) => {
                    map.next_value::<IgnoredAny>()?;
                    Node::Skipped
                }
                _ => map.next_value_seed(self.0.at(Some(&key)))?,
            };
            entries.push((key, value));
        }
        Ok(Node::Table(entries))
    }
}
