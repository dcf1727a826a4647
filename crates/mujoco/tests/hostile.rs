//! Issue #17, item 3: MJCFs that MuJoCo 2.2 cannot survive are refused before
//! `mj_loadXML` sees them: nan/inf/1e308 in a site or geom position hung inside
//! `mj_setLengthRange`; a zero timestep made every fixed-duration run step forever.

use mujoco22::{Error, Model};

/// A one-muscle arm (a spatial tendon over a site, so mj_setLengthRange runs).
fn arm(site_pos: &str, geom_size: &str, timestep: &str) -> String {
    format!(
        r#"<mujoco>
  <!-- a comment with pos="nan" is not the model -->
  <option timestep="{timestep}"/>
  <worldbody>
    <site name="origin" pos="0 0 0.5"/>
    <body name="arm" pos="0 0 0">
      <joint name="elbow" type="hinge" axis="0 1 0"/>
      <geom name="forearm" type="capsule" fromto="0 0 0 0.3 0 0" size="{geom_size}"/>
      <site name="insertion" pos="{site_pos}"/>
    </body>
  </worldbody>
  <tendon>
    <spatial name="t"><site site="origin"/><site site="insertion"/></spatial>
  </tendon>
  <actuator><muscle name="m" tendon="t"/></actuator>
</mujoco>"#
    )
}

#[test]
fn the_arm_loads_as_written() {
    Model::from_xml_str(&arm("0.2 0 0", "0.03", "0.002")).expect("the valid arm loads");
}

#[test]
fn non_finite_or_huge_numbers_and_a_zero_timestep_are_refused_before_mujoco() {
    let cases = [
        (arm("nan 0 0", "0.03", "0.002"), "pos"),
        (arm("0.2 inf 0", "0.03", "0.002"), "pos"),
        (arm("0.2 0 -Infinity", "0.03", "0.002"), "pos"),
        (arm("1e308 0 0", "0.03", "0.002"), "pos"),
        (arm("0.2 0 0", "NaN", "0.002"), "size"),
        (arm("0.2 0 0", "1e308", "0.002"), "size"),
        (arm("0.2 0 0", "0.03", "0.000"), "timestep"),
        (arm("0.2 0 0", "0.03", "-0.002"), "timestep"),
        (arm("0.2 0 0", "0.03", "nan"), "timestep"),
    ];
    for (xml, attr) in cases {
        match Model::from_xml_str(&xml) {
            Err(Error::Load { message, .. }) => {
                assert!(message.contains(&format!("{attr}=")), "{attr}: {message}");
                assert!(message.contains("line "), "{message}");
            }
            Err(e) => panic!("{attr}: another error {e}"),
            Ok(_) => panic!("{attr}: loaded"),
        }
    }
}
