//! The integration tests of the search side (falsify, bracket, certify x attack), which take
//! minutes, in a binary of their own: `cargo test --test search`.

mod bracket;
mod certify_attack;
mod falsify;
