//! The follow-the-leader error metric E of eq. 14.
