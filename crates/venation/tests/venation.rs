//! The checks of issue 12 item 1 on a small blade (a few thousand nodes).

use sprig_venation::{Blade, Pattern, Venation, VenationError, VenationParams, grow};

fn blade() -> Blade {
    // An ovate blade, widest below the middle, pointed at the tip.
    Blade::from_fn(1.0, 33, |v| {
        0.6 * (std::f32::consts::PI * v.powf(0.8)).sin().max(0.0)
    })
    .unwrap()
}

fn params(pattern: Pattern, seed: u64) -> VenationParams {
    VenationParams {
        pattern,
        seed,
        ..VenationParams::default()
    }
}

/// Nodes reachable from the root along all edges, undirected.
fn reached(v: &Venation) -> usize {
    let n = v.nodes.len();
    let mut adj = vec![Vec::new(); n];
    for &(a, b) in &v.edges {
        adj[a as usize].push(b as usize);
        adj[b as usize].push(a as usize);
    }
    let mut seen = vec![false; n];
    let mut stack = vec![v.root as usize];
    seen[v.root as usize] = true;
    let mut count = 0;
    while let Some(i) = stack.pop() {
        count += 1;
        for &j in &adj[i] {
            if !seen[j] {
                seen[j] = true;
                stack.push(j);
            }
        }
    }
    count
}

#[test]
fn same_seed_same_graph_other_seed_other_graph() {
    for pattern in [Pattern::Open, Pattern::Closed] {
        let a = grow(&blade(), &params(pattern, 7)).unwrap();
        let b = grow(&blade(), &params(pattern, 7)).unwrap();
        let c = grow(&blade(), &params(pattern, 8)).unwrap();
        assert_eq!(a, b, "{pattern:?}");
        assert_ne!(a, c, "{pattern:?}");
        assert!(
            a.nodes.len() > 200,
            "{pattern:?}: only {} nodes",
            a.nodes.len()
        );
    }
}

#[test]
fn every_node_lies_inside_the_blade() {
    let blade = blade();
    for pattern in [Pattern::Open, Pattern::Closed] {
        let v = grow(&blade, &params(pattern, 3)).unwrap();
        for (i, n) in v.nodes.iter().enumerate() {
            assert!(
                blade.contains([n[0], n[1]], 1.0),
                "{pattern:?}: node {i} at {n:?}"
            );
        }
    }
}

#[test]
fn every_node_lies_inside_the_blade_at_every_growth_stage() {
    // With fewer steps the blade stops earlier; each run's final stage is an earlier
    // stage of a longer run's schedule only approximately, so check each run itself at
    // several step counts, the primordium included.
    let blade = blade();
    for steps in [1, 5, 40] {
        let p = VenationParams {
            steps,
            ..params(Pattern::Open, 4)
        };
        let v = grow(&blade, &p).unwrap();
        for n in &v.nodes {
            assert!(blade.contains([n[0], n[1]], 1.0), "steps {steps}: {n:?}");
        }
    }
}

#[test]
fn open_patterns_are_trees_rooted_at_the_base() {
    for seed in 1..4 {
        let v = grow(&blade(), &params(Pattern::Open, seed)).unwrap();
        assert_eq!(v.edges.len(), v.nodes.len() - 1);
        assert_eq!(reached(&v), v.nodes.len());
        assert_eq!(v.nodes[v.root as usize][..2], [0.0, 0.0]);
        let mut has_parent = vec![false; v.nodes.len()];
        for &(_, c) in &v.edges {
            assert!(!has_parent[c as usize], "node {c} has two parents");
            has_parent[c as usize] = true;
        }
        assert!(!has_parent[v.root as usize]);
    }
}

#[test]
fn closed_patterns_have_loops() {
    let v = grow(&blade(), &params(Pattern::Closed, 1)).unwrap();
    assert!(
        v.edges.len() >= v.nodes.len(),
        "{} edges, {} nodes",
        v.edges.len(),
        v.nodes.len()
    );
    assert!(v.loop_edges().len() >= 5, "{} loops", v.loop_edges().len());
    assert_eq!(reached(&v), v.nodes.len());
}

#[test]
fn widths_obey_the_pipe_model_at_every_branch() {
    for (pattern, exponent) in [
        (Pattern::Open, 2.0),
        (Pattern::Open, 3.0),
        (Pattern::Closed, 2.5),
    ] {
        let p = VenationParams {
            pipe_exponent: exponent,
            ..params(pattern, 5)
        };
        let v = grow(&blade(), &p).unwrap();
        let n = v.nodes.len();
        let mut sum = vec![0.0f64; n];
        let mut children = vec![0usize; n];
        for &(a, c) in v.tree_edges() {
            sum[a as usize] += (v.nodes[c as usize][2] as f64).powf(exponent as f64);
            children[a as usize] += 1;
        }
        let mut branches = 0;
        for i in 0..n {
            let w = v.nodes[i][2] as f64;
            if children[i] == 0 {
                assert!((w - p.tip_width as f64).abs() < 1e-9, "tip {i}: {w}");
                continue;
            }
            branches += (children[i] > 1) as usize;
            let lhs = w.powf(exponent as f64);
            assert!(
                (lhs - sum[i]).abs() <= 1e-4 * sum[i],
                "node {i}: {lhs} vs {}",
                sum[i]
            );
        }
        assert!(branches > 10, "{pattern:?}: {branches} branch nodes");
        let root = v.nodes[v.root as usize][2];
        assert!(v.nodes.iter().all(|q| q[2] <= root * 1.0001));
    }
}

#[test]
fn smaller_kill_distance_gives_denser_veins() {
    let count = |kd: f32| {
        let p = VenationParams {
            kill_distance: kd,
            ..params(Pattern::Open, 2)
        };
        grow(&blade(), &p).unwrap().nodes.len()
    };
    let (fine, coarse) = (count(0.005), count(0.02));
    assert!(fine > coarse, "d_k 0.005: {fine} nodes, 0.02: {coarse}");
}

#[test]
fn graph_json_has_the_issue_format() {
    let v = grow(&blade(), &params(Pattern::Open, 1)).unwrap();
    let mut buf = Vec::new();
    v.write_graph_json(&mut buf).unwrap();
    let j: serde_json::Value = serde_json::from_slice(&buf).unwrap();
    assert_eq!(j["nodes"].as_array().unwrap().len(), v.nodes.len());
    assert_eq!(j["nodes"][1].as_array().unwrap().len(), 3);
    assert_eq!(j["edges"][0].as_array().unwrap().len(), 2);
    assert_eq!(j["edges"][0][1], 1);
    assert_eq!(j["root"], v.root);
}

fn err(p: VenationParams) -> String {
    grow(&blade(), &p).unwrap_err().to_string()
}

#[test]
fn impossible_parameters_are_errors_naming_the_parameter() {
    let d = VenationParams::default;
    let e = err(VenationParams { step: 0.0, ..d() });
    assert!(e.contains("step") && e.contains("> 0"), "{e}");
    let e = err(VenationParams {
        kill_distance: -1.0,
        ..d()
    });
    assert!(e.contains("kill_distance") && e.contains("> 0"), "{e}");
    let e = err(VenationParams {
        kill_distance: 0.05,
        ..d()
    });
    assert!(
        e.contains("kill_distance") && e.contains("birth_distance_veins"),
        "{e}"
    );
    let e = err(VenationParams {
        birth_distance_sources: f32::NAN,
        ..d()
    });
    assert!(e.contains("birth_distance_sources"), "{e}");
    let e = err(VenationParams { steps: 0, ..d() });
    assert!(e.contains("steps") && e.contains("1..="), "{e}");
    let e = err(VenationParams {
        pipe_exponent: 4.0,
        ..d()
    });
    assert!(e.contains("pipe_exponent") && e.contains("[2, 3]"), "{e}");
    let e = err(VenationParams {
        initial_scale: 0.0,
        ..d()
    });
    assert!(e.contains("initial_scale"), "{e}");
    let tiny = VenationParams {
        step: 1e-5,
        kill_distance: 2e-5,
        birth_distance_sources: 1e-4,
        birth_distance_veins: 1e-4,
        ..d()
    };
    assert!(matches!(
        grow(&blade(), &tiny),
        Err(VenationError::TooManySources { .. })
    ));
    assert!(err(tiny).contains("sources"));
}

#[test]
fn bad_blades_are_errors() {
    assert!(
        Blade::new(vec![0.1, 0.2], 0.0)
            .unwrap_err()
            .to_string()
            .contains("length")
    );
    assert!(Blade::new(vec![0.1, 0.2], f32::INFINITY).is_err());
    assert!(matches!(
        Blade::new(vec![0.1], 1.0),
        Err(VenationError::WidthFunction(_))
    ));
    assert!(matches!(
        Blade::new(vec![0.1, -0.2], 1.0),
        Err(VenationError::WidthFunction(_))
    ));
    assert!(matches!(
        Blade::new(vec![0.0, 0.0], 1.0),
        Err(VenationError::WidthFunction(_))
    ));
}

/// Fuzzing `read_venation` (artifacts `timeout-7086b97b`, `timeout-24b782c4`: width
/// functions reaching 500 000 and 900 000 on a blade 1 long, 20 steps of 10 darts) found
/// growth taking seconds: its search grids were sized for the sources such a blade could
/// hold (millions of cells, built again at each refill), not for the 200 darts thrown.
/// Sized for the darts, the growth runs as on any blade: inside it, one graph.
#[test]
fn a_blade_far_larger_than_its_darts_grows() {
    for width in [5e5, 9e5] {
        let blade = Blade::new(vec![0.06, 0.24, width, 0.2], 1.0).unwrap();
        let p = VenationParams {
            steps: 20,
            darts_per_step: 10,
            ..VenationParams::for_blade(&blade, Pattern::Open, 0.05, 0.2, 0.025)
        };
        p.validate(&blade).unwrap();
        let v = grow(&blade, &p).unwrap();
        assert!(!v.nodes.is_empty());
        assert!(
            v.nodes.iter().all(|n| n[1] >= 0.0 && n[1] <= 1.0),
            "{width}"
        );
        assert_eq!(reached(&v), v.nodes.len(), "{width}: one graph");
    }
}
