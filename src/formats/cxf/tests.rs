//! Tests of the CxF3 writer and reader.

use super::write::{escaped, num};
use super::*;

/// A multi-angle instrument export in the usual layout: `cc:` prefix,
/// one ColorSpecification per angle, each Object's values referring to
/// them, the grid in the specification's WavelengthRange.
const INSTRUMENT: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<cc:CxF xmlns:cc="http://colorexchangeformat.com/CxF3-core" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance">
  <cc:FileInformation><cc:Creator>Spectro 12</cc:Creator></cc:FileInformation>
  <cc:Resources>
<cc:ObjectCollection>
  <cc:Object ObjectType="Standard" Name="Silver &amp; blue" Id="o1">
    <cc:CreationDate>2025-01-02T03:04:05Z</cc:CreationDate>
    <cc:ColorValues>
      <cc:ReflectanceSpectrum ColorSpecification="m15" StartWL="400">1.2 1.25
        1.3</cc:ReflectanceSpectrum>
      <cc:ColorCIELab ColorSpecification="m15"><cc:L>120.5</cc:L><cc:A>-1.25</cc:A><cc:B>3e-1</cc:B></cc:ColorCIELab>
      <cc:ColorCIELab ColorSpecification="m45"><cc:L>60</cc:L><cc:A>0</cc:A><cc:B>-2</cc:B></cc:ColorCIELab>
      <cc:ColorSRGB ColorSpecification="m45"><cc:R>1</cc:R><cc:G>2</cc:G><cc:B>3</cc:B></cc:ColorSRGB>
    </cc:ColorValues>
    <cc:PhysicalAttributes><cc:Image ImageFileName="a.png">iVBORw0KGgo=</cc:Image></cc:PhysicalAttributes>
  </cc:Object>
  <cc:Object ObjectType="Trial" Name="Trial 1" Id="o2">
    <cc:CreationDate>2025-01-02T03:04:05Z</cc:CreationDate>
    <cc:ColorValues>
      <cc:ColorCIEXYZ ColorSpecification="m45"><cc:X>40.5</cc:X><cc:Y>42</cc:Y><cc:Z>35.25</cc:Z></cc:ColorCIEXYZ>
    </cc:ColorValues>
  </cc:Object>
  <cc:Object ObjectType="Substrate" Name="no colour" Id="o3">
    <cc:CreationDate>2025-01-02T03:04:05Z</cc:CreationDate>
  </cc:Object>
</cc:ObjectCollection>
<cc:ColorSpecificationCollection>
  <cc:ColorSpecification Id="m15">
    <cc:TristimulusSpec><cc:Illuminant>D50</cc:Illuminant><cc:Observer>10_Degree</cc:Observer><cc:Method>E308_Table5</cc:Method></cc:TristimulusSpec>
    <cc:MeasurementSpec>
      <cc:MeasurementType>Spectrum_Reflectance</cc:MeasurementType>
      <cc:GeometryChoice><cc:MultiAngle><cc:BRDFAngle Notation="45as15"><cc:IlluminationAngle>45</cc:IlluminationAngle><cc:Aspecular>15</cc:Aspecular></cc:BRDFAngle></cc:MultiAngle></cc:GeometryChoice>
      <cc:WavelengthRange StartWL="400" Increment="10"/>
    </cc:MeasurementSpec>
  </cc:ColorSpecification>
  <cc:ColorSpecification Id="m45">
    <cc:TristimulusSpec><cc:CustomIlluminant Name="LED"><cc:SpectralPoint WL="400">1</cc:SpectralPoint></cc:CustomIlluminant><cc:Observer>2_Degree</cc:Observer><cc:Method>E308_1nm</cc:Method></cc:TristimulusSpec>
    <cc:MeasurementSpec>
      <cc:MeasurementType>Spectrum_Reflectance</cc:MeasurementType>
      <cc:GeometryChoice><cc:MultiAngle><cc:BRDFAngle Notation="45as45"><cc:IlluminationAngle>45</cc:IlluminationAngle><cc:Aspecular>45</cc:Aspecular><cc:Azimuth>-90</cc:Azimuth></cc:BRDFAngle></cc:MultiAngle></cc:GeometryChoice>
    </cc:MeasurementSpec>
  </cc:ColorSpecification>
</cc:ColorSpecificationCollection>
  </cc:Resources>
</cc:CxF>
"#;

#[test]
fn reads_an_instrument_export() {
    let m = read_measurements(INSTRUMENT.as_bytes()).unwrap();
    assert_eq!(m.len(), 3, "{m:#?}");
    // Object 1 at two geometries: named with the notation.
    assert_eq!(m[0].name, "Silver & blue (45as15)");
    assert_eq!(
        (m[0].incidence_deg, m[0].aspecular_deg, m[0].azimuth_deg),
        (45.0, 15.0, None)
    );
    assert_eq!(m[0].lab, Some([120.5, -1.25, 0.3]));
    assert_eq!(m[0].xyz, None);
    assert_eq!(m[0].spectrum, Some((400.0, 10.0, vec![1.2, 1.25, 1.3])));
    assert_eq!(m[0].illuminant.as_deref(), Some("D50"));
    assert_eq!(m[0].observer.as_deref(), Some("10_Degree"));
    assert_eq!(m[1].name, "Silver & blue (45as45)");
    assert_eq!((m[1].aspecular_deg, m[1].azimuth_deg), (45.0, Some(-90.0)));
    assert_eq!(m[1].lab, Some([60.0, 0.0, -2.0]));
    assert_eq!(m[1].spectrum, None);
    assert_eq!(m[1].illuminant.as_deref(), Some("Custom"));
    assert_eq!(m[1].observer.as_deref(), Some("2_Degree"));
    // Object 2 at one geometry keeps its name; Object 3 has no values.
    assert_eq!(m[2].name, "Trial 1");
    assert_eq!(m[2].xyz, Some([40.5, 42.0, 35.25]));
}

/// One specification listing every angle: each value names its own by
/// the angle's Notation; the default namespace instead of a prefix.
#[test]
fn one_specification_with_several_angles() {
    let doc = r#"<CxF xmlns="http://colorexchangeformat.com/CxF3-core"><Resources>
<ObjectCollection><Object ObjectType="Standard" Name="s" Id="a"><CreationDate>2025-01-01T00:00:00</CreationDate><ColorValues>
<ColorCIELab ColorSpecification="ma" Name="45as-15"><L>150</L><A>1</A><B>2</B></ColorCIELab>
<ColorCIELab ColorSpecification="ma" Name="45as110"><L>20</L><A>3</A><B>4</B></ColorCIELab>
</ColorValues></Object></ObjectCollection>
<ColorSpecificationCollection><ColorSpecification Id="ma"><MeasurementSpec><MeasurementType>Spectrum_Reflectance</MeasurementType>
<GeometryChoice><MultiAngle>
<BRDFAngle Notation="45as-15"><IlluminationAngle>45</IlluminationAngle><Aspecular>-15</Aspecular></BRDFAngle>
<BRDFAngle Notation="45as110"><IlluminationAngle>45</IlluminationAngle><Aspecular>110</Aspecular></BRDFAngle>
</MultiAngle></GeometryChoice></MeasurementSpec></ColorSpecification></ColorSpecificationCollection>
</Resources></CxF>"#;
    let m = read_measurements(doc.as_bytes()).unwrap();
    assert_eq!(m.len(), 2);
    assert_eq!(
        (m[0].aspecular_deg, m[0].lab),
        (-15.0, Some([150.0, 1.0, 2.0]))
    );
    assert_eq!(
        (m[1].aspecular_deg, m[1].lab),
        (110.0, Some([20.0, 3.0, 4.0]))
    );
    assert_eq!(m[1].name, "s (45as110)");
    assert_eq!(m[0].illuminant, None);
    // A Name that matches no Notation is refused where it stands.
    let bad = doc.replace("Name=\"45as110\"", "Name=\"45as75\"");
    let e = read_measurements(bad.as_bytes()).unwrap_err();
    assert_eq!(e.path, "Object[1]/ColorValues/ColorCIELab[2]");
    assert!(e.message.contains("Notation"), "{e}");
}

fn error_of(doc: &str) -> CxfError {
    read_measurements(doc.as_bytes()).unwrap_err()
}

#[test]
fn errors_name_the_element() {
    let e = error_of(&INSTRUMENT.replace("<cc:L>120.5</cc:L>", "<cc:L>bright</cc:L>"));
    assert_eq!(e.path, "Object[1]/ColorValues/ColorCIELab[1]/L");
    assert!(
        e.message.contains("finite number") && e.message.contains("bright"),
        "{e}"
    );
    for not_finite in ["NaN", "INF", "-inf", "1e400"] {
        let e = error_of(
            &INSTRUMENT.replace("<cc:X>40.5</cc:X>", &format!("<cc:X>{not_finite}</cc:X>")),
        );
        assert_eq!(
            e.path, "Object[2]/ColorValues/ColorCIEXYZ/X",
            "{not_finite}"
        );
    }
    let e = error_of(&INSTRUMENT.replace("<cc:B>3e-1</cc:B>", ""));
    assert_eq!(e.path, "Object[1]/ColorValues/ColorCIELab[1]");
    assert!(e.message.contains("no B"), "{e}");
    let e = error_of(&INSTRUMENT.replace(
        "ColorSpecification=\"m45\"><cc:X>",
        "ColorSpecification=\"m99\"><cc:X>",
    ));
    assert_eq!(e.path, "Object[2]/ColorValues/ColorCIEXYZ");
    assert!(e.message.contains("'m99'"), "{e}");
    let e = error_of(&INSTRUMENT.replace(
        "<cc:MultiAngle><cc:BRDFAngle Notation=\"45as15\"><cc:IlluminationAngle>45</cc:IlluminationAngle><cc:Aspecular>15</cc:Aspecular></cc:BRDFAngle></cc:MultiAngle>",
        "<cc:SphereGeometry>Specular_Included</cc:SphereGeometry>",
    ));
    assert_eq!(
        e.path,
        "ColorSpecification[1]/MeasurementSpec/GeometryChoice"
    );
    assert!(e.message.contains("MultiAngle"), "{e}");
    let e = error_of(&INSTRUMENT.replace(
        "<cc:Illuminant>D50</cc:Illuminant>",
        "<cc:Illuminant>D51</cc:Illuminant>",
    ));
    assert_eq!(e.path, "ColorSpecification[1]/TristimulusSpec/Illuminant");
    let e = error_of(&INSTRUMENT.replace(" Increment=\"10\"", ""));
    assert_eq!(e.path, "Object[1]/ColorValues/ReflectanceSpectrum");
    assert!(e.message.contains("Increment"), "{e}");
    let e = error_of(&INSTRUMENT.replace("1.25\n", "1.25 x\n"));
    assert!(e.message.contains("spectral value 3"), "{e}");
    let e = error_of(&INSTRUMENT.replace("<cc:Aspecular>15</cc:Aspecular>", ""));
    assert_eq!(
        e.path,
        "ColorSpecification[1]/MeasurementSpec/GeometryChoice/MultiAngle/BRDFAngle"
    );
    assert!(e.message.contains("no Aspecular"), "{e}");
    let e = error_of(&INSTRUMENT.replace("Id=\"m45\"", "Id=\"m15\""));
    assert!(e.message.contains("two ColorSpecifications"), "{e}");
    let e = error_of(&INSTRUMENT.replace(
        "<cc:ColorCIELab ColorSpecification=\"m45\">",
        "<cc:ColorCIELab ColorSpecification=\"m15\">",
    ));
    assert!(e.message.contains("a second <ColorCIELab>"), "{e}");
}

#[test]
fn refuses_what_is_not_cxf3() {
    for (doc, part) in [
        ("", "no root element"),
        ("<CxF/>", "root element"),
        ("<x:CxF xmlns:x=\"http://example.com/other\"/>", "root element"),
        ("<cc:CxF xmlns:cc=\"http://colorexchangeformat.com/CxF3-core\"/>", "no Resources"),
        ("<cc:CxF xmlns:cc=\"http://colorexchangeformat.com/CxF3-core\"/><more/>", "after the end"),
        ("<cc:CxF xmlns:cc=\"http://colorexchangeformat.com/CxF3-core\"><zz:Resources/></cc:CxF>", "undeclared namespace prefix"),
        ("<cc:CxF xmlns:cc=\"http://colorexchangeformat.com/CxF3-core\"><cc:Resources>", "truncated"),
        ("<cc:CxF xmlns:cc=\"http://colorexchangeformat.com/CxF3-core\"></cc:Resources>", "well-formed"),
        ("<!DOCTYPE lol [<!ENTITY a \"aaaaaaaa\"><!ENTITY b \"&a;&a;&a;&a;\">]><cc:CxF xmlns:cc=\"http://colorexchangeformat.com/CxF3-core\">&b;</cc:CxF>", "DOCTYPE"),
        ("hello <cc:CxF xmlns:cc=\"http://colorexchangeformat.com/CxF3-core\"/>", "before the root"),
    ] {
        let e = error_of(doc);
        assert!(e.message.contains(part), "{doc:?}: {e}");
    }
    let e = read_measurements(b"<cc:CxF \xff/>").unwrap_err();
    assert!(e.message.contains("not UTF-8"), "{e}");
    let e = error_of(&INSTRUMENT.replace("Spectrum_Reflectance", "&foo;"));
    assert!(
        e.message.contains("&foo;") || e.message.contains("foo"),
        "{e}"
    );
}

#[test]
fn bounds_hostile_input() {
    // Nesting far deeper than the bound, and unbalanced.
    let deep = format!(
        "<cc:CxF xmlns:cc=\"{CXF_NAMESPACE}\">{}",
        "<cc:Resources>".repeat(100_000)
    );
    let e = error_of(&deep);
    assert!(e.message.contains("deeper than 64"), "{e}");
    // Deep but under the bound, in elements the reader skips: fine.
    let skipped = format!(
        "<cc:CxF xmlns:cc=\"{CXF_NAMESPACE}\"><cc:Resources>{}{}</cc:Resources></cc:CxF>",
        "<a>".repeat(60),
        "</a>".repeat(60)
    );
    assert!(error_of(&skipped)
        .message
        .contains("no Resources/ObjectCollection/Object"));
    // Too many objects.
    let object = "<cc:Object ObjectType=\"S\" Name=\"n\" Id=\"i\"/>";
    let many = format!(
        "<cc:CxF xmlns:cc=\"{CXF_NAMESPACE}\"><cc:Resources><cc:ObjectCollection>{}</cc:ObjectCollection></cc:Resources></cc:CxF>",
        object.repeat(MAX_OBJECTS + 1)
    );
    assert!(error_of(&many).message.contains("more than 10000 objects"));
    // A spectrum text longer than the bound; a long skipped text is fine.
    let long = INSTRUMENT.replace("1.2 1.25", &"0.5 ".repeat(MAX_TEXT_BYTES / 4 + 1));
    assert!(error_of(&long).message.contains("longer than"));
    let image = INSTRUMENT.replace("iVBORw0KGgo=", &"A".repeat(2 * MAX_TEXT_BYTES));
    assert_eq!(read_measurements(image.as_bytes()).unwrap().len(), 3);
}

/// Every prefix of a valid document, and deterministic garbage, give an
/// error or measurements, never a panic.
#[test]
fn truncated_and_garbage_input_never_panics() {
    let doc = INSTRUMENT.as_bytes();
    for end in 0..doc.len() {
        let _ = read_measurements(&doc[..end]);
    }
    assert!(read_measurements(&doc[..doc.len() - 12]).is_err());
    // xorshift64: bytes flipped in the document, and pure noise.
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    for _ in 0..2000 {
        let mut bytes = doc.to_vec();
        for _ in 0..1 + next() % 4 {
            let i = (next() % bytes.len() as u64) as usize;
            let alphabet = b"<>&;\"'/=: \x00\xc3a1";
            bytes[i] = alphabet[(next() % alphabet.len() as u64) as usize];
        }
        let _ = read_measurements(&bytes);
        let noise: Vec<u8> = (0..next() % 200).map(|_| next() as u8).collect();
        let _ = read_measurements(&noise);
    }
}

#[test]
fn cxf_grids() {
    let grid =
        |start: f64, stop: f64, step: f64| cxf_grid(&crate::spectral::arange(start, stop, step));
    assert_eq!(
        grid(380.0, 780.0, 10.0),
        Ok(CxfGrid {
            start_nm: 380,
            increment_nm: 10
        })
    );
    assert_eq!(
        grid(360.0, 830.0, 1.0),
        Ok(CxfGrid {
            start_nm: 360,
            increment_nm: 1
        })
    );
    assert_eq!(
        grid(400.0, 700.0, 20.0),
        Ok(CxfGrid {
            start_nm: 400,
            increment_nm: 20
        })
    );
    for (bad, part) in [
        (grid(380.0, 780.0, 4.0), "steps by 4 nm"),
        (grid(380.0, 780.0, 2.5), "steps by 2.5 nm"),
        (grid(380.5, 780.0, 5.0), "starts at 380.5 nm"),
        (grid(355.0, 780.0, 5.0), "starts at 355 nm"),
        (grid(410.0, 780.0, 10.0), "starts at 410 nm"),
        (
            cxf_grid(&[380.0, 390.0, 410.0]),
            "wavelength 3 is 410 nm, not 400 nm",
        ),
        (cxf_grid(&[400.0]), "at least 2"),
        (cxf_grid(&[]), "at least 2"),
    ] {
        let message = bad.unwrap_err();
        assert!(
            message.contains(part) && message.contains("1, 2, 5, 10 or 20 nm"),
            "{message}"
        );
    }
}

#[test]
fn numbers_read_back_as_the_same_f64() {
    assert_eq!(num(-0.0), "0");
    assert_eq!(num(0.1), "0.1");
    assert_eq!(num(45.0), "45");
    assert_eq!(num(-15.0), "-15");
    assert_eq!(num(4.2e-7), "4.2e-7");
    assert_eq!(num(3e20), "3e20");
    for x in [
        f64::MIN_POSITIVE,
        5e-324,
        1e-5,
        9.999_999_999_999_999e-6,
        0.1 + 0.2,
        1.0 / 3.0,
        123_456.789_012_345_67,
        1e16,
        f64::MAX,
        -2.5e-300,
    ] {
        assert_eq!(num(x).parse::<f64>().unwrap(), x, "{x:e}");
    }
}

#[test]
fn text_is_escaped_and_kept_to_xml_characters() {
    assert_eq!(
        escaped("a<b & \"c\" 'd'>"),
        "a&lt;b &amp; &quot;c&quot; &apos;d&apos;&gt;"
    );
    assert_eq!(escaped("bell\u{7}\u{0}tab\tok\u{fffe}"), "belltab\tok");
}

#[test]
fn brdf_angles_invert_the_observation() {
    for psi in [0.0, 17.0, 45.0, 80.0] {
        for theta in [0.0, 10.0, 45.0, 65.0, 89.0] {
            for phi in [-180.0, -90.0, -30.0, 0.0, 45.0, 90.0, 180.0] {
                let (inc, gamma, azimuth) = brdf_angle_of_observation(psi, theta, phi);
                assert_eq!(inc, psi);
                let (t, p) = observation_of_brdf_angle(inc, gamma, Some(azimuth));
                assert!((t - theta).abs() < 1e-12, "{psi} {theta} {phi}: {t}");
                // θ = 0 has no azimuth; ±180° are the same direction.
                if theta > 0.0 {
                    let d = (p - phi).rem_euclid(360.0);
                    assert!(
                        !(1e-12..=360.0 - 1e-12).contains(&d),
                        "{psi} {theta} {phi}: {p}"
                    );
                }
            }
        }
    }
    assert_eq!(
        brdf_angle_of_observation(45.0, 30.0, 0.0),
        (45.0, 15.0, 0.0)
    );
    assert_eq!(
        brdf_angle_of_observation(45.0, 65.0, -180.0),
        (45.0, 110.0, 0.0)
    );
    assert_eq!(notation(45.0, 15.0, 0.0), "45as15");
    assert_eq!(notation(45.0, -15.0, 0.0), "45as-15");
    assert_eq!(notation(30.0, 10.0, 90.0), "30as10az90");
}

/// A document of three objects: in range, β ≥ 3, and (as the ASTM E308
/// weights' negative lobes could give) negative X and L*.
fn sample<'a>(spectra: &'a [Vec<f64>; 3], spd: &'a ([f64; 3], [f64; 3])) -> CxfDocument<'a> {
    let object = |i: usize, name: &str, lab: [f64; 3], xyz: [f64; 3]| CxfObject {
        name: name.to_string(),
        incidence_deg: 45.0,
        aspecular_deg: [15.0, 0.0, 110.0][i],
        azimuth_deg: 0.0,
        geometry_deg: [45.0, [30.0, 45.0, 65.0][i], [0.0, 0.0, 180.0][i]],
        lab,
        xyz,
        spectrum: &spectra[i],
    };
    CxfDocument {
        creator: "Glint test".into(),
        created: "2026-01-02T03:04:05Z".into(),
        description: "a <test> & more".into(),
        comment: String::new(),
        tags: vec![("FlopIndex".into(), "12.5".into())],
        illuminant: CxfIlluminant::Custom {
            wavelengths_nm: &spd.0,
            values: &spd.1,
        },
        observer: "10_Degree",
        method: "E308_Table5",
        grid: CxfGrid {
            start_nm: 400,
            increment_nm: 20,
        },
        objects: vec![
            object(
                0,
                "45/30/0 & \"friends\"",
                [50.0, 1.5, -2.25],
                [20.0, 18.5, 15.0],
            ),
            object(1, "mirror", [650.5, 0.5, 2.0], [19000.0, 19500.0, 16000.0]),
            object(2, "odd", [-0.001, 0.0, 0.0], [-1e-6, 1e-7, 2e-7]),
        ],
    }
}

#[test]
fn written_documents_read_back() {
    let spectra = [
        vec![0.25, 0.5, 0.75],
        vec![150.0, 2.9, 160.0],
        vec![1e-9, 2e-9, 3e-9],
    ];
    let spd = ([400.0, 450.5, 700.0], [0.0, 1.0, 0.5]);
    let doc = sample(&spectra, &spd);
    let xml = write_document(&doc).unwrap();
    assert!(xml.starts_with("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<cc:CxF xmlns:cc=\"http://colorexchangeformat.com/CxF3-core\">"));
    assert!(xml.contains("<cc:Description>a &lt;test&gt; &amp; more</cc:Description>"));
    assert!(xml.contains("<cc:SpectralPoint WL=\"450.5\">1</cc:SpectralPoint>"));
    // The in-range object in the core; the others' values that the
    // core cannot hold in Glint's block, each said in a Comment.
    assert_eq!(xml.matches("<cc:ReflectanceSpectrum ").count(), 2);
    assert_eq!(xml.matches("<glint:ReflectanceSpectrum ").count(), 1);
    assert_eq!(
        xml.matches("<cc:Comment>Outside the CxF3 core ranges")
            .count(),
        2
    );
    assert!(xml.contains("CIELAB (L* = -0.001; CxF3 allows L* &gt;= 0); XYZ (-1e-6, 1e-7, 2e-7;"));
    assert_eq!(xml.matches("<glint:ColorCIELab>").count(), 1);
    assert_eq!(xml.matches("<glint:ColorCIEXYZ>").count(), 1);
    let m = read_measurements(xml.as_bytes()).unwrap();
    assert_eq!(m.len(), 3);
    for (read, (written, spectrum)) in m.iter().zip(doc.objects.iter().zip(&spectra)) {
        assert_eq!(read.name, written.name);
        assert_eq!(read.lab, Some(written.lab));
        assert_eq!(read.xyz, Some(written.xyz));
        assert_eq!(read.spectrum, Some((400.0, 20.0, spectrum.clone())));
        assert_eq!(
            (read.incidence_deg, read.aspecular_deg, read.azimuth_deg),
            (45.0, written.aspecular_deg, Some(0.0))
        );
        assert_eq!(read.illuminant.as_deref(), Some("Custom"));
        assert_eq!(read.observer.as_deref(), Some("10_Degree"));
    }
    // Standard illuminant: the white point on the Illuminant element.
    let mut standard = sample(&spectra, &spd);
    standard.illuminant = CxfIlluminant::Standard {
        name: "D65",
        white_xyz: [95.04, 100.0, 108.88],
    };
    let xml = write_document(&standard).unwrap();
    assert!(xml.contains("<cc:Illuminant X=\"95.04\" Y=\"100\" Z=\"108.88\">D65</cc:Illuminant>"));
    assert_eq!(
        read_measurements(xml.as_bytes()).unwrap()[0]
            .illuminant
            .as_deref(),
        Some("D65")
    );
}

/// An Object none of whose values fits has no ColorValues (the schema
/// allows none, not an empty one); all of them are read back.
#[test]
fn an_object_with_nothing_in_range() {
    let spectra = [
        vec![0.25, 0.5, 0.75],
        vec![0.1, 0.2, 0.3],
        vec![5.0, 6.0, 7.0],
    ];
    let spd = ([400.0, 500.0, 700.0], [0.5, 1.0, 0.5]);
    let xml = write_document(&sample(&spectra, &spd)).unwrap();
    assert_eq!(xml.matches("<cc:ColorValues>").count(), 2);
    let m = read_measurements(xml.as_bytes()).unwrap();
    assert_eq!(m[2].spectrum, Some((400.0, 20.0, vec![5.0, 6.0, 7.0])));
    assert_eq!(m[2].lab, Some([-0.001, 0.0, 0.0]));
    assert_eq!(m[2].xyz, Some([-1e-6, 1e-7, 2e-7]));
}

#[test]
fn the_writer_refuses_what_would_be_invalid() {
    let spectra = [
        vec![0.25, 0.5, 0.75],
        vec![0.1, 0.2, 0.3],
        vec![0.1, 0.2, 0.3],
    ];
    let spd = ([400.0, 500.0, 700.0], [0.5, 1.0, 0.5]);
    let mut doc = sample(&spectra, &spd);
    doc.objects[1].lab[2] = f64::NAN;
    assert!(write_document(&doc).unwrap_err().contains("not finite"));
    let nan = [
        vec![0.25, f64::INFINITY, 0.75],
        vec![0.1, 0.2, 0.3],
        vec![0.1, 0.2, 0.3],
    ];
    assert!(write_document(&sample(&nan, &spd)).is_err());
    let short = [vec![0.25, 0.5, 0.75], vec![0.1, 0.2], vec![0.1, 0.2, 0.3]];
    assert!(write_document(&sample(&short, &spd)).is_err());
    let mut doc = sample(&spectra, &spd);
    doc.grid.increment_nm = 4;
    assert!(write_document(&doc).is_err());
    let mut doc = sample(&spectra, &spd);
    doc.observer = "CIE1931_2";
    assert!(write_document(&doc).is_err());
}

#[test]
fn brdf_angles_to_observation() {
    // The multi-angle convention of /v1/multiangle (color::multiangle).
    for gamma in crate::color::multiangle::ASPECULAR_DEG {
        assert_eq!(
            observation_of_brdf_angle(45.0, gamma, None),
            crate::color::multiangle::observation_of_aspecular(gamma)
        );
    }
    // An azimuth turns the plane of the viewing direction.
    assert_eq!(
        observation_of_brdf_angle(45.0, 15.0, Some(90.0)),
        (30.0, 90.0)
    );
    assert_eq!(
        observation_of_brdf_angle(45.0, 75.0, Some(90.0)),
        (30.0, -90.0)
    );
    assert_eq!(
        observation_of_brdf_angle(30.0, 30.0, Some(-45.0)),
        (0.0, -45.0)
    );
    assert_eq!(
        observation_of_brdf_angle(45.0, 110.0, Some(0.0)),
        (65.0, 180.0)
    );
}
