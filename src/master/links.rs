//! Connections resolved to value references, grouped into one fmi2Get*/fmi2Set* pair per run of
//! consecutive links, and the order they are propagated in Initialization Mode.

use super::types::VarType;

/// A connection resolved to value references.
#[derive(Debug, Clone)]
pub(crate) struct Link {
    pub from: (usize, u32),
    pub to: (usize, u32),
    pub ty: VarType,
}

/// Consecutive connections (in the system file's order) of one type from one FMU to another:
/// one fmi2Get* and one fmi2Set* call carry them all. The values are the same as link by link:
/// a set on `to` cannot change an output of `from` (`from != to`) read later in the group.
#[derive(Debug, Clone)]
pub(crate) struct LinkGroup {
    pub from: usize,
    pub to: usize,
    pub ty: VarType,
    pub from_vrs: Vec<u32>,
    pub to_vrs: Vec<u32>,
}
/// Link groups by the topological rank of their source FMU (Kahn's algorithm over the
/// connection graph, ties in unit order; FMUs on a cycle come last, in unit order), stable.
pub(crate) fn init_order(groups: &[LinkGroup], n_units: usize) -> Vec<usize> {
    let mut indegree = vec![0usize; n_units];
    let mut edges: Vec<(usize, usize)> = groups
        .iter()
        .filter(|g| g.from != g.to)
        .map(|g| (g.from, g.to))
        .collect();
    edges.sort_unstable();
    edges.dedup();
    for &(_, to) in &edges {
        indegree[to] += 1;
    }
    let mut rank = vec![usize::MAX; n_units];
    let mut next = 0;
    while let Some(u) = (0..n_units).find(|&u| rank[u] == usize::MAX && indegree[u] == 0) {
        rank[u] = next;
        next += 1;
        for &(from, to) in &edges {
            if from == u {
                indegree[to] -= 1;
            }
        }
    }
    let mut order: Vec<usize> = (0..groups.len()).collect();
    order.sort_by_key(|&i| (rank[groups[i].from], groups[i].from));
    order
}

pub(crate) fn group_links(links: &[Link]) -> Vec<LinkGroup> {
    let mut groups: Vec<LinkGroup> = Vec::new();
    for l in links {
        let ty = l.ty.call_type();
        match groups.last_mut() {
            Some(g) if g.from == l.from.0 && g.to == l.to.0 && g.ty == ty && g.from != g.to => {
                g.from_vrs.push(l.from.1);
                g.to_vrs.push(l.to.1);
            }
            _ => groups.push(LinkGroup {
                from: l.from.0,
                to: l.to.0,
                ty,
                from_vrs: vec![l.from.1],
                to_vrs: vec![l.to.1],
            }),
        }
    }
    groups
}

#[cfg(test)]
mod tests {
    use super::*;

    fn link(from: (usize, u32), to: (usize, u32), ty: VarType) -> Link {
        Link { from, to, ty }
    }

    /// Initialization Mode propagates sources first: a chain listed backwards (power <- thermal
    /// <- entry, units 2 <- 1 <- 0 written as 1 -> 2 before 0 -> 1) is reordered; the FMUs of a
    /// cycle (3 <-> 4) come last, in unit order, after everything that feeds them.
    #[test]
    fn initialization_propagates_sources_first() {
        let g = group_links(&[
            link((1, 1), (2, 10), VarType::Real),
            link((0, 2), (1, 11), VarType::Real),
            link((4, 3), (3, 12), VarType::Real),
            link((3, 4), (4, 13), VarType::Real),
            link((0, 5), (3, 14), VarType::Real),
        ]);
        let order = init_order(&g, 5);
        let from: Vec<usize> = order.iter().map(|&i| g[i].from).collect();
        assert_eq!(from, vec![0, 0, 1, 3, 4]);
        assert_eq!(order[..2], [1, 4]);
    }

    /// Consecutive links of one type between one pair of FMUs share a call; a change of pair or
    /// type, or a link back into the same FMU, starts a new group; the order is kept.
    #[test]
    fn links_are_grouped_by_consecutive_pairs() {
        let links = [
            link((0, 1), (1, 10), VarType::Real),
            link((0, 2), (1, 11), VarType::Real),
            link((0, 3), (2, 20), VarType::Boolean),
            link((1, 4), (2, 21), VarType::Real),
            link((0, 5), (1, 12), VarType::Real),
            link((2, 6), (2, 22), VarType::Real),
            link((2, 7), (2, 23), VarType::Real),
            link((0, 8), (2, 24), VarType::Enumeration),
            link((0, 9), (2, 25), VarType::Integer),
        ];
        let g = group_links(&links);
        let shape: Vec<(usize, usize, Vec<u32>, Vec<u32>)> = g
            .iter()
            .map(|g| (g.from, g.to, g.from_vrs.clone(), g.to_vrs.clone()))
            .collect();
        assert_eq!(
            shape,
            vec![
                (0, 1, vec![1, 2], vec![10, 11]),
                (0, 2, vec![3], vec![20]),
                (1, 2, vec![4], vec![21]),
                (0, 1, vec![5], vec![12]),
                (2, 2, vec![6], vec![22]),
                (2, 2, vec![7], vec![23]),
                (0, 2, vec![8, 9], vec![24, 25]),
            ]
        );
        assert_eq!(g[1].ty, VarType::Boolean);
        assert_eq!(g[6].ty, VarType::Integer);
    }
}
