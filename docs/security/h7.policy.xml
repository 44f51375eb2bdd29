<?xml version="1.0" encoding="UTF-8"?>
<!-- SROS2 access control for the walking system (README "Deployment", "Who may command the
     robot"): one enclave per node, on its host (operator, brain, robot); each node may
     publish and subscribe its own topics (docs/interfaces.md) and nothing else, plus what
     every rclpy node needs (rosout, parameter_events, its parameter services).
     ros2 security generate_artifacts -k KEYSTORE -p docs/security/h7.policy.xml -->
<policy version="0.2.0">
  <enclaves>
    <enclave path="/h7/robot/h7_sim_bridge">
      <profiles>
        <profile ns="/" node="h7_sim_bridge">
          <topics publish="ALLOW">
            <topic>balancer/correction</topic>
            <topic>clock</topic>
            <topic>diagnostics</topic>
            <topic>imu</topic>
            <topic>joint_states</topic>
            <topic>l_sole/wrench</topic>
            <topic>odom</topic>
            <topic>parameter_events</topic>
            <topic>r_sole/wrench</topic>
            <topic>rosout</topic>
            <topic>zmp/measured</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>balancer/reference</topic>
            <topic>joint_commands</topic>
            <topic>sim/external_wrench</topic>
            <topic>walking/payload</topic>
          </topics>
          <services reply="ALLOW">
            <service>~/describe_parameters</service>
            <service>~/get_parameter_types</service>
            <service>~/get_parameters</service>
            <service>~/list_parameters</service>
            <service>~/set_parameters</service>
            <service>~/set_parameters_atomically</service>
            <service>~/get_type_description</service>
            <service>sim/unpause</service>
          </services>
        </profile>
      </profiles>
    </enclave>
    <enclave path="/h7/robot/trajectory_manager">
      <profiles>
        <profile ns="/" node="trajectory_manager">
          <topics publish="ALLOW">
            <topic>balancer/reference</topic>
            <topic>diagnostics</topic>
            <topic>joint_commands</topic>
            <topic>parameter_events</topic>
            <topic>rosout</topic>
            <topic>walking/executed</topic>
            <topic>walking/generation_request</topic>
            <topic>walking/measured_soles</topic>
            <topic>walking/phase</topic>
            <topic>zmp/desired</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>clock</topic>
            <topic>cmd_vel</topic>
            <topic>imu</topic>
            <topic>joint_states</topic>
            <topic>l_sole/wrench</topic>
            <topic>r_sole/wrench</topic>
            <topic>walking/desired_zmp</topic>
            <topic>walking/joint_trajectory</topic>
            <topic>walking/root_trajectory</topic>
            <topic>walking/step_cycle</topic>
            <topic>walking/trajectory_info</topic>
          </topics>
          <services reply="ALLOW">
            <service>~/describe_parameters</service>
            <service>~/get_parameter_types</service>
            <service>~/get_parameters</service>
            <service>~/list_parameters</service>
            <service>~/set_parameters</service>
            <service>~/set_parameters_atomically</service>
            <service>~/get_type_description</service>
          </services>
        </profile>
      </profiles>
    </enclave>
    <enclave path="/h7/brain/pattern_generator">
      <profiles>
        <profile ns="/" node="pattern_generator">
          <topics publish="ALLOW">
            <topic>diagnostics</topic>
            <topic>parameter_events</topic>
            <topic>rosout</topic>
            <topic>walking/desired_zmp</topic>
            <topic>walking/joint_trajectory</topic>
            <topic>walking/plan_request</topic>
            <topic>walking/planned_footprints</topic>
            <topic>walking/root_trajectory</topic>
            <topic>walking/trajectory_info</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>clock</topic>
            <topic>diagnostics</topic>
            <topic>walking/arm_posture</topic>
            <topic>walking/executed</topic>
            <topic>walking/footprints</topic>
            <topic>walking/generation_request</topic>
            <topic>walking/measured_soles</topic>
            <topic>walking/payload</topic>
            <topic>walking/torso_posture</topic>
          </topics>
          <services reply="ALLOW">
            <service>~/describe_parameters</service>
            <service>~/get_parameter_types</service>
            <service>~/get_parameters</service>
            <service>~/list_parameters</service>
            <service>~/set_parameters</service>
            <service>~/set_parameters_atomically</service>
            <service>~/get_type_description</service>
          </services>
        </profile>
      </profiles>
    </enclave>
    <enclave path="/h7/brain/footprint_planner">
      <profiles>
        <profile ns="/" node="footprint_planner_node">
          <topics publish="ALLOW">
            <topic>parameter_events</topic>
            <topic>rosout</topic>
            <topic>walking/footprints</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>clock</topic>
            <topic>cmd_vel</topic>
            <topic>walking/plan_request</topic>
            <topic>walking/step_cycle</topic>
          </topics>
          <services reply="ALLOW">
            <service>~/describe_parameters</service>
            <service>~/get_parameter_types</service>
            <service>~/get_parameters</service>
            <service>~/list_parameters</service>
            <service>~/set_parameters</service>
            <service>~/set_parameters_atomically</service>
            <service>~/get_type_description</service>
          </services>
        </profile>
      </profiles>
    </enclave>
    <enclave path="/h7/operator/teleop">
      <profiles>
        <profile ns="/" node="joy_teleop">
          <topics publish="ALLOW">
            <topic>cmd_vel</topic>
            <topic>parameter_events</topic>
            <topic>rosout</topic>
            <topic>walking/arm_posture</topic>
            <topic>walking/payload</topic>
            <topic>walking/step_cycle</topic>
            <topic>walking/torso_posture</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>joy</topic>
          </topics>
          <services reply="ALLOW">
            <service>~/describe_parameters</service>
            <service>~/get_parameter_types</service>
            <service>~/get_parameters</service>
            <service>~/list_parameters</service>
            <service>~/set_parameters</service>
            <service>~/set_parameters_atomically</service>
            <service>~/get_type_description</service>
          </services>
        </profile>
        <profile ns="/" node="teleop_keyboard">
          <topics publish="ALLOW">
            <topic>cmd_vel</topic>
            <topic>parameter_events</topic>
            <topic>rosout</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>teleop/keys</topic>
          </topics>
          <services reply="ALLOW">
            <service>~/describe_parameters</service>
            <service>~/get_parameter_types</service>
            <service>~/get_parameters</service>
            <service>~/list_parameters</service>
            <service>~/set_parameters</service>
            <service>~/set_parameters_atomically</service>
            <service>~/get_type_description</service>
          </services>
        </profile>
        <profile ns="/" node="teleop">
          <topics publish="ALLOW">
            <topic>cmd_vel</topic>
            <topic>parameter_events</topic>
            <topic>rosout</topic>
            <topic>walking/arm_posture</topic>
            <topic>walking/payload</topic>
            <topic>walking/step_cycle</topic>
            <topic>walking/torso_posture</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>clock</topic>
            <topic>diagnostics</topic>
          </topics>
          <services reply="ALLOW">
            <service>~/describe_parameters</service>
            <service>~/get_parameter_types</service>
            <service>~/get_parameters</service>
            <service>~/list_parameters</service>
            <service>~/set_parameters</service>
            <service>~/set_parameters_atomically</service>
            <service>~/get_type_description</service>
          </services>
        </profile>
      </profiles>
    </enclave>
    <enclave path="/h7/operator/recorder">
      <profiles>
        <profile ns="/" node="recorder">
          <topics publish="ALLOW">
            <topic>parameter_events</topic>
            <topic>rosout</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>balancer/correction</topic>
            <topic>balancer/reference</topic>
            <topic>clock</topic>
            <topic>cmd_vel</topic>
            <topic>diagnostics</topic>
            <topic>imu</topic>
            <topic>joint_commands</topic>
            <topic>joint_states</topic>
            <topic>l_sole/wrench</topic>
            <topic>odom</topic>
            <topic>r_sole/wrench</topic>
            <topic>sim/external_wrench</topic>
            <topic>walking/arm_posture</topic>
            <topic>walking/desired_zmp</topic>
            <topic>walking/executed</topic>
            <topic>walking/footprints</topic>
            <topic>walking/generation_request</topic>
            <topic>walking/joint_trajectory</topic>
            <topic>walking/measured_soles</topic>
            <topic>walking/payload</topic>
            <topic>walking/phase</topic>
            <topic>walking/plan_request</topic>
            <topic>walking/planned_footprints</topic>
            <topic>walking/root_trajectory</topic>
            <topic>walking/step_cycle</topic>
            <topic>walking/torso_posture</topic>
            <topic>walking/trajectory_info</topic>
            <topic>zmp/desired</topic>
            <topic>zmp/measured</topic>
          </topics>
          <services reply="ALLOW">
            <service>~/describe_parameters</service>
            <service>~/get_parameter_types</service>
            <service>~/get_parameters</service>
            <service>~/list_parameters</service>
            <service>~/set_parameters</service>
            <service>~/set_parameters_atomically</service>
            <service>~/get_type_description</service>
          </services>
        </profile>
      </profiles>
    </enclave>
  </enclaves>
</policy>
