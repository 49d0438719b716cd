//! Learning: [`codec`] turns percept bits into table keys and neighbour sets, [`table`] holds
//! Q values densely or sparsely, [`learner`] is one-step Q-learning with structural spread and
//! percolation, [`clustering`] is [MC91]'s statistical clustering.

pub mod clustering;
pub mod codec;
pub mod learner;
pub mod table;
