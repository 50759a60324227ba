//! Table validation, GUID and XML generation on hand-made tables.

use aem_fmu::xml::model_description_xml_for;
use aem_fmu::{guid, BaseUnit, ModelInfo, UnitDef, Variable};
use sha2::Digest;

static UNITS: &[UnitDef] = &[
    UnitDef::new("1", BaseUnit::ONE),
    UnitDef::new(
        "m",
        BaseUnit {
            m: 1,
            ..BaseUnit::ONE
        },
    ),
];

const fn info(vars: &'static [Variable]) -> ModelInfo {
    ModelInfo {
        model_name: "T",
        model_identifier: "T",
        description: "",
        author: "",
        version: "",
        copyright: aem_fmu::COPYRIGHT,
        license: aem_fmu::LICENSE,
        units: UNITS,
        types: &[],
        capabilities: aem_fmu::Capabilities::NONE,
        variables: vars,
        default_experiment: None,
    }
}

fn errors(i: &ModelInfo) -> String {
    i.validate().unwrap_err().to_string()
}

#[test]
fn rejects_bad_tables_with_clear_messages() {
    static DUP: &[Variable] = &[
        Variable::real("a", 1)
            .parameter()
            .fixed()
            .start_real(1.0)
            .unit("1"),
        Variable::real("a", 1).output().unit("1"),
    ];
    let e = errors(&info(DUP));
    assert!(e.contains("variable \"a\" (vr=1): duplicate name"), "{e}");
    assert!(e.contains("duplicate value reference 1"), "{e}");

    static NOSTART: &[Variable] = &[
        Variable::real("u", 1).input().unit("1"),
        Variable::real("p", 2).parameter().fixed().unit("1"),
    ];
    let e = errors(&info(NOSTART));
    assert!(e.contains("\"u\" (vr=1): a start value is required"), "{e}");
    assert!(e.contains("\"p\" (vr=2): a start value is required"), "{e}");

    static COMBOS: &[Variable] = &[
        Variable::real("a", 1)
            .parameter()
            .continuous()
            .start_real(0.0)
            .unit("1"),
        Variable::real("b", 2)
            .input()
            .constant()
            .start_real(0.0)
            .unit("1"),
        Variable::integer("c", 3).output().continuous(),
        Variable::real("d", 4)
            .parameter()
            .fixed()
            .initial(aem_fmu::Initial::Calculated)
            .unit("1"),
        Variable::real("e", 5).output().start_real(1.0).unit("1"),
    ];
    let e = errors(&info(COMBOS));
    assert!(
        e.contains("\"a\" (vr=1): causality=parameter with variability=continuous is not allowed"),
        "{e}"
    );
    assert!(
        e.contains("\"b\" (vr=2): causality=input with variability=constant"),
        "{e}"
    );
    assert!(
        e.contains("\"c\" (vr=3): only Real variables may be continuous"),
        "{e}"
    );
    assert!(
        e.contains("\"d\" (vr=4): initial=calculated is not allowed"),
        "{e}"
    );
    assert!(
        e.contains("\"e\" (vr=5): a start value is not allowed"),
        "{e}"
    );

    static UNITS_BAD: &[Variable] = &[
        Variable::real("a", 1).output(),
        Variable::real("b", 2).output().unit("furlong"),
        Variable::integer("c", 3).output().unit("1"),
        Variable::real("d", 4)
            .parameter()
            .fixed()
            .start_real(5.0)
            .unit("1")
            .max(1.0),
        Variable::real("e", 5)
            .parameter()
            .fixed()
            .start_real(f64::NAN)
            .unit("1"),
    ];
    let e = errors(&info(UNITS_BAD));
    assert!(e.contains("\"a\" (vr=1): every Real needs a unit"), "{e}");
    assert!(e.contains("unit \"furlong\" is not declared"), "{e}");
    assert!(
        e.contains("\"c\" (vr=3): only Real variables may have a unit"),
        "{e}"
    );
    assert!(
        e.contains("\"d\" (vr=4): start value 5 outside [min, max]"),
        "{e}"
    );
    assert!(
        e.contains("\"e\" (vr=5): start value NaN is not finite"),
        "{e}"
    );

    static BAD_TYPE: &[Variable] = &[Variable::real("a", 1)
        .parameter()
        .fixed()
        .start_integer(1)
        .unit("1")];
    assert!(errors(&info(BAD_TYPE)).contains("start value of type Integer for a Real variable"));
}

#[test]
#[should_panic(expected = "duplicate name")]
fn xml_generation_refuses_an_invalid_table() {
    static DUP: &[Variable] = &[
        Variable::real("a", 1).output().unit("1"),
        Variable::real("a", 2).output().unit("1"),
    ];
    model_description_xml_for(&info(DUP));
}

#[test]
fn guid_changes_with_any_table_change() {
    static A: &[Variable] = &[Variable::real("x", 1).output().unit("m")];
    static B: &[Variable] = &[Variable::real("x", 2).output().unit("m")];
    static C: &[Variable] = &[Variable::real("x", 1).output().unit("1")];
    static D: &[Variable] = &[Variable::real("x", 1)
        .output()
        .unit("m")
        .describe("changed")];
    let g = [A, B, C, D].map(|v| guid(&info(v)));
    for i in 0..4 {
        assert_eq!(g[i].len(), 38);
        assert!(g[i].starts_with('{') && g[i].ends_with('}'));
        assert_eq!(g[i].matches('-').count(), 4);
        for j in 0..i {
            assert_ne!(g[i], g[j]);
        }
    }
    assert_eq!(guid(&info(A)), g[0], "deterministic");
    let mut other = info(A);
    other.model_identifier = "U";
    assert_ne!(guid(&other), g[0]);
}

#[test]
fn guid_is_the_sha256_of_the_description_alone() {
    // A table in a static and an equal one built at run time, in other memory: one GUID.
    static A: &[Variable] = &[
        Variable::real("p", 1)
            .parameter()
            .fixed()
            .start_real(2.0)
            .unit("m"),
        Variable::real("y", 2).output().unit("m").describe("y"),
    ];
    let built: Vec<Variable> = ["p", "y"]
        .iter()
        .zip(1..)
        .map(|(name, vr)| match *name {
            "p" => Variable::real(name, vr)
                .parameter()
                .fixed()
                .start_real(2.0)
                .unit("m"),
            _ => Variable::real(name, vr).output().unit("m").describe("y"),
        })
        .collect();
    let b = info(built.leak());
    assert!(!std::ptr::eq(A, b.variables));
    let a = info(A);
    assert_eq!(guid(&a), guid(&b));
    // It is the SHA-256 (first 16 bytes) of the generated description with guid="".
    let xml = model_description_xml_for(&a);
    let attr = format!(" guid=\"{}\"", guid(&a));
    assert_eq!(xml.matches(&attr).count(), 1, "{xml}");
    let canonical = xml.replace(&attr, " guid=\"\"");
    let d = sha2::Sha256::digest(canonical.as_bytes());
    let x: String = d[..16].iter().map(|b| format!("{b:02x}")).collect();
    let mut want = String::from("{");
    for (i, c) in x.chars().enumerate() {
        if [8, 12, 16, 20].contains(&i) {
            want.push('-');
        }
        want.push(c);
    }
    want.push('}');
    assert_eq!(guid(&a), want);
}

#[test]
fn xml_omits_empty_structure_lists_and_lists_initial_unknowns() {
    static NO_OUT: &[Variable] = &[Variable::real("p", 1)
        .parameter()
        .fixed()
        .start_real(1.0)
        .unit("1")];
    let x = model_description_xml_for(&info(NO_OUT));
    assert!(x.contains("<ModelStructure/>"), "{x}");
    assert!(!x.contains("<Outputs"));

    static OUT: &[Variable] = &[
        Variable::real("p", 7)
            .parameter()
            .fixed()
            .start_real(1.0)
            .unit("1"),
        Variable::real("y", 3).output().unit("m").min(0.0),
        Variable::real("z", 4)
            .output()
            .initial(aem_fmu::Initial::Exact)
            .start_real(2.0)
            .unit("m"),
        Variable::real("c", 5)
            .calculated_parameter()
            .fixed()
            .unit("m"),
    ];
    let x = model_description_xml_for(&info(OUT));
    let outputs = x
        .split("<Outputs>")
        .nth(1)
        .unwrap()
        .split("</Outputs>")
        .next()
        .unwrap();
    assert!(
        outputs.contains("index=\"2\"") && outputs.contains("index=\"3\""),
        "{x}"
    );
    let iu = x
        .split("<InitialUnknowns>")
        .nth(1)
        .unwrap()
        .split("</InitialUnknowns>")
        .next()
        .unwrap();
    assert!(
        iu.contains("index=\"2\"") && iu.contains("index=\"4\"") && !iu.contains("index=\"3\""),
        "{x}"
    );
    assert!(x.contains("valueReference=\"7\""));
    assert!(x.contains("<Real unit=\"m\" min=\"0.0\"/>"), "{x}");
    assert!(x.contains("<BaseUnit m=\"1\"/>"), "{x}");
    assert!(x.contains("initial=\"exact\""));
}

#[test]
fn model_exchange_is_declared_from_the_derivatives() {
    // a CS-only table: no <ModelExchange>, no event indicators, no <Derivatives>
    static CS: &[Variable] = &[Variable::real("y", 1).output().unit("m")];
    let x = model_description_xml_for(&info(CS));
    assert!(!x.contains("<ModelExchange"), "{x}");
    assert!(!x.contains("<Derivatives"), "{x}");
    assert!(x.contains("numberOfEventIndicators=\"0\""), "{x}");
    assert!(!info(CS).is_model_exchange());

    static ME: &[Variable] = &[
        Variable::real("time", 0).independent().unit("1"),
        Variable::real("u", 3).input().start_real(0.0).unit("1"),
        Variable::real("h", 1)
            .output()
            .unit("m")
            .nominal(2.0)
            .min(0.0),
        Variable::real("der_h", 2)
            .local()
            .unit("m")
            .derivative_of(1)
            .output_deps(&[1, 3]),
        Variable::real("h_margin", 4)
            .local()
            .unit("m")
            .event_indicator(),
        Variable::real("z2", 5).output().unit("1").event_indicator(),
    ];
    let i = info(ME);
    i.validate().unwrap();
    assert!(i.is_model_exchange());
    assert_eq!(i.states().len(), 1);
    assert_eq!(i.states()[0].unwrap().name, "h");
    assert_eq!(i.event_indicators().len(), 2);
    let x = model_description_xml_for(&i);
    assert!(x.contains("numberOfEventIndicators=\"2\""), "{x}");
    assert!(
        x.contains("<ModelExchange modelIdentifier=\"T\" needsExecutionTool=\"false\" completedIntegratorStepNotNeeded=\"false\""),
        "{x}"
    );
    // ModelExchange before CoSimulation (the FMI 2.0 schema's order)
    assert!(x.find("<ModelExchange").unwrap() < x.find("<CoSimulation").unwrap());
    // der_h (index 4) is the derivative of h (index 3), which depends on h and u (3, 2)
    assert!(x.contains("<Real derivative=\"3\" unit=\"m\"/>"), "{x}");
    assert!(
        x.contains("<Real unit=\"m\" min=\"0.0\" nominal=\"2.0\"/>"),
        "{x}"
    );
    assert!(
        x.contains(
            "<Derivatives>\n      <Unknown index=\"4\" dependencies=\"2 3\" dependenciesKind=\"dependent dependent\"/>\n    </Derivatives>"
        ),
        "{x}"
    );
    // the state and its derivative are initial unknowns (both initial="calculated")
    assert!(
        x.contains("<InitialUnknowns>\n      <Unknown index=\"3\"/>\n      <Unknown index=\"4\"/>\n      <Unknown index=\"6\"/>\n    </InitialUnknowns>"),
        "{x}"
    );
}

#[test]
fn rejects_bad_model_exchange_declarations() {
    static BAD: &[Variable] = &[
        Variable::real("p", 1)
            .parameter()
            .fixed()
            .start_real(1.0)
            .unit("1"),
        Variable::real("s", 2).output().unit("1"),
        // derivative of a parameter, of a variable that does not exist, two of one state
        Variable::real("der_p", 3)
            .local()
            .unit("1")
            .derivative_of(1),
        Variable::real("der_q", 4)
            .local()
            .unit("1")
            .derivative_of(99),
        Variable::real("der_s", 5)
            .local()
            .unit("1")
            .derivative_of(2),
        Variable::real("der_s2", 6)
            .local()
            .unit("1")
            .derivative_of(2),
        Variable::real("n", 7).output().unit("1").nominal(0.0),
        Variable::integer("zi", 8).output().event_indicator(),
    ];
    let e = errors(&info(BAD));
    for want in [
        "variable \"der_p\" (vr=3): the state \"p\" must be a continuous Real local or output",
        "variable \"der_q\" (vr=4): derivative of vr=99, which does not exist",
        "variable \"der_s2\" (vr=6): state vr=2 has two derivatives",
        "variable \"n\" (vr=7): nominal 0 must be a finite Real > 0",
        "variable \"zi\" (vr=8): an event indicator must be a continuous Real local or output",
    ] {
        assert!(e.contains(want), "{want}\n{e}");
    }
    static NO_STATE: &[Variable] = &[Variable::real("z", 1).local().unit("1").event_indicator()];
    let e = errors(&info(NO_STATE));
    assert!(
        e.contains(
            "variable \"z\" (vr=1): an event indicator needs Model Exchange (a continuous state)"
        ),
        "{e}"
    );
}
