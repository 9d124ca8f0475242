//! A format-neutral document tree of a TOML or JSON file, keeping the keys' order and
//! refusing duplicate keys. The tree is built as the parser reads (serde), and the value of
//! a key its table does not know ([`Schema`]) is skipped unread, so that a huge unknown
//! array costs no memory here before the walker names the key.

use std::cell::Cell;
use std::collections::HashSet;
use std::fmt;

use serde::de::{self, DeserializeSeed, Deserializer, IgnoredAny, MapAccess, SeqAccess, Visitor};

use crate::model::limits::MAX_INPUT_VALUES;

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

impl Node {
    /// Whether the string `s` is among the tree's values (at any depth).
    pub(crate) fn holds_str(&self, s: &str) -> bool {
        match self {
            Node::Str(v) => v == s,
            Node::Table(entries) => entries.iter().any(|(_, n)| n.holds_str(s)),
            Node::Array(items) => items.iter().any(|n| n.holds_str(s)),
            _ => false,
        }
    }
}

/// The keys the walker knows in the table at a key path (the path's keys from the top,
/// array indices left out; `[]` is the top level), or `None` where every key is kept: the
/// walker's own lists, so that the tree and the walker agree on what is unknown.
pub(crate) type Schema = fn(&[String]) -> Option<&'static [&'static str]>;

/// Builds a [`Node`] at a key path, skipping the values of keys its [`Schema`] does not know
/// and counting the values it keeps against a limit ([`Budget`]).
pub(crate) struct NodeSeed<'a> {
    keys: Schema,
    path: &'a [String],
    budget: &'a Budget,
}

/// The values a tree may still take (a document's arrays, tables and scalars together):
/// past [`MAX_INPUT_VALUES`] building stops with an error.
#[derive(Debug, Default)]
pub(crate) struct Budget {
    used: Cell<usize>,
}

impl Budget {
    /// Whether more values than [`MAX_INPUT_VALUES`] were met (the error of the parse that
    /// stopped is then this one).
    pub(crate) fn exceeded(&self) -> bool {
        self.used.get() > MAX_INPUT_VALUES
    }

    /// Counts one more value; the error once there are more than [`MAX_INPUT_VALUES`].
    fn take<E: de::Error>(&self) -> Result<(), E> {
        let used = self.used.get() + 1;
        self.used.set(used);
        if used > MAX_INPUT_VALUES {
            return Err(E::custom("too many values"));
        }
        Ok(())
    }
}

impl<'a> NodeSeed<'a> {
    /// The seed of a whole document.
    pub(crate) fn root(keys: Schema, budget: &'a Budget) -> Self {
        NodeSeed {
            keys,
            path: &[],
            budget,
        }
    }

    /// The seed of a value at `path` (an array's elements keep their array's path).
    fn at<'b>(&self, path: &'b [String]) -> NodeSeed<'b>
    where
        'a: 'b,
    {
        NodeSeed {
            keys: self.keys,
            path,
            budget: self.budget,
        }
    }
}

impl<'de> DeserializeSeed<'de> for NodeSeed<'_> {
    type Value = Node;

    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Node, D::Error> {
        self.budget.take()?;
        d.deserialize_any(NodeVisitor(self))
    }
}

/// The key under which the toml crate passes date-times through serde.
const TOML_DATETIME_KEY: &str = "$__toml_private_datetime";

struct NodeVisitor<'a>(NodeSeed<'a>);

impl<'de> Visitor<'de> for NodeVisitor<'_> {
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
        while let Some(x) = seq.next_element_seed(self.0.at(self.0.path))? {
            v.push(x);
        }
        Ok(Node::Array(v))
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Node, A::Error> {
        let known = (self.0.keys)(self.0.path);
        let mut entries: Vec<(String, Node)> = Vec::new();
        let mut seen: HashSet<String> = HashSet::new();
        let mut path = self.0.path.to_vec();
        while let Some(key) = map.next_key::<String>()? {
            if key == TOML_DATETIME_KEY {
                let _: de::IgnoredAny = map.next_value()?;
                return Ok(Node::Datetime);
            }
            if !seen.insert(key.clone()) {
                return Err(de::Error::custom(format_args!("duplicate key `{key}`")));
            }
            let value = match known {
                Some(k) if !k.contains(&key.as_str()) => {
                    map.next_value::<IgnoredAny>()?;
                    Node::Skipped
                }
                _ => {
                    path.push(key.clone());
                    let value = map.next_value_seed(self.0.at(&path));
                    path.pop();
                    value?
                }
            };
            entries.push((key, value));
        }
        Ok(Node::Table(entries))
    }
}
