//! Follow-the-leader analysis: the error metric of eq. 14, deployments and the exact-FTL
//! conditions of Sec. IV–V.

pub mod metric;
