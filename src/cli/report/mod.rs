//! Text reports on standard output, one module per command's report (JSON output is each
//! command's own serialization and stays with it).

pub(crate) mod attack;
pub(crate) mod bracket;
pub(crate) mod certificate;
pub(crate) mod checks;
pub(crate) mod design;
pub(crate) mod falsify;
pub(crate) mod summary;
pub(crate) mod wrap;
