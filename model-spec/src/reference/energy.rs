//! Kinetic and potential energy summed over bodies from their own velocities and positions:
//! `T = sum 1/2 v_i^T I_i v_i`, `V = -sum m_i g^T p_ci`. Used by the tests to check
//! `M` (T = 1/2 qd^T M qd) and `g` (g = dV/dq) without going through RNEA or CRBA.

use super::Reference;

impl Reference {
    pub fn kinetic_energy(&mut self, q: &[f64], qd: &[f64]) -> f64 {
        self.update_transforms(q);
        self.update_velocities(qd);
        let ws = &self.workspace;
        self.chain.links.iter().enumerate().map(|(i, link)| 0.5 * ws.velocity[i].dot(link.inertia.apply(ws.velocity[i]))).sum()
    }

    pub fn potential_energy(&mut self, q: &[f64]) -> f64 {
        self.update_transforms(q);
        let g = self.chain.model.gravity;
        let ws = &self.workspace;
        self.chain
            .links
            .iter()
            .enumerate()
            .filter(|(_, l)| l.inertia.mass > 0.0)
            .map(|(i, l)| {
                let com = ws.world[i].apply(l.inertia.first_moment.scale(1.0 / l.inertia.mass));
                -l.inertia.mass * g.dot(com)
            })
            .sum()
    }
}
