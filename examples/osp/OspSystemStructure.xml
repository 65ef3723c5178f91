<?xml version="1.0" encoding="UTF-8"?>
<!-- Two accpot instances in the Open Simulation Platform: "vessel" (the paper's forced heave at
     the defaults) stands for any FMU that moves the body; its heave motion drives "hydro" in
     input mode (motion.heave.mode_number = 3: libcosim cannot set the enumeration
     motion.heave.mode). Run after fmu/build.sh, e.g. with libcosimpy's
     CosimExecution.from_osp_config_file(osp_path="examples/osp"); tests/python/test_masters.py
     runs it. How to use the hydro instance's forces in a host: docs/fmu.md, "Inputs, outputs and
     coupling to a host". -->
<OspSystemStructure xmlns="http://opensimulationplatform.com/MSMI/OSPSystemStructure" version="0.1">
  <StartTime>0.0</StartTime>
  <BaseStepSize>0.05</BaseStepSize>
  <Algorithm>fixedStep</Algorithm>
  <Simulators>
    <Simulator name="vessel" source="../../target/fmu/accpot.fmu"/>
    <Simulator name="hydro" source="../../target/fmu/accpot.fmu">
      <InitialValues>
        <InitialValue variable="motion.heave.mode_number"><Integer value="3"/></InitialValue>
      </InitialValues>
    </Simulator>
  </Simulators>
  <Connections>
    <VariableConnection>
      <Variable simulator="vessel" name="body.heave.position"/>
      <Variable simulator="hydro" name="input.heave.position"/>
    </VariableConnection>
    <VariableConnection>
      <Variable simulator="vessel" name="body.heave.velocity"/>
      <Variable simulator="hydro" name="input.heave.velocity"/>
    </VariableConnection>
    <VariableConnection>
      <Variable simulator="vessel" name="body.heave.acceleration"/>
      <Variable simulator="hydro" name="input.heave.acceleration"/>
    </VariableConnection>
  </Connections>
</OspSystemStructure>
