//! The paper's study (Fig. 3–5) as data (being written).
