//! Composite rigid body algorithm (Featherstone 2008, Table 6.2; `HandC.m`): the joint-space
//! inertia matrix `M(q)` from composite inertias accumulated tip to root.

use super::Reference;

impl Reference {
    /// `M(q)`, row-major `nq x nq`.
    pub fn mass_matrix_into(&mut self, m: &mut [f64], q: &[f64]) {
        self.update_transforms(q);
        let links = &self.chain.links;
        let ws = &mut self.workspace;
        let nq = links.len();
        for (ic, link) in ws.composite.iter_mut().zip(links) {
            *ic = link.inertia;
        }
        for i in (1..nq).rev() {
            let to_parent = ws.xup[i].transpose_apply_inertia(&ws.composite[i]);
            ws.composite[i - 1] = ws.composite[i - 1] + to_parent;
        }
        for i in 0..nq {
            let mut fh = ws.composite[i].apply(links[i].subspace);
            let ci = links[i].coordinate;
            m[ci * nq + ci] = links[i].subspace.dot(fh);
            for j in (0..i).rev() {
                fh = ws.xup[j + 1].transpose_apply_force(fh);
                let cj = links[j].coordinate;
                let h = links[j].subspace.dot(fh);
                m[ci * nq + cj] = h;
                m[cj * nq + ci] = h;
            }
        }
    }

    pub fn mass_matrix(&mut self, q: &[f64]) -> Vec<f64> {
        let nq = self.nq();
        let mut m = vec![0.0; nq * nq];
        self.mass_matrix_into(&mut m, q);
        m
    }
}
