//! SAC training pieces (paper section 3.1, Algorithm 1, Appendix A): the replay buffer
//! ([`replay`]), the agent with its networks and update ([`agent`], [`steps`]), the fused
//! Adam ([`adam`]) and checkpoints with model saving ([`checkpoint`]). Built on the
//! inference half above it in [`crate::sac`]; the episode loop is [`crate::train`].

pub mod adam;
pub mod agent;
pub mod checkpoint;
pub mod replay;
pub mod sides;
pub mod steps;

#[cfg(test)]
mod tests;
