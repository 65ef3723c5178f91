<?xml version="1.0" encoding="utf-8" ?>
<!-- OSP-IS view of accpot.fmu: the hydrodynamic side of a rigid-body bond. The body's velocity
     comes in (input.<dof>.velocity, used where motion.<dof>.mode = input: in an
     OspSystemStructure.xml, motion.<dof>.mode_number = 3), the force per unit length goes out;
     sway and heave along the earth-fixed axes, roll about the body origin. Input mode reads
     input.<dof>.position and input.<dof>.acceleration as well: connect them beside the bond (an
     unconnected input stays 0). -->
<OspModelDescription xmlns="https://open-simulation-platform.com/OspModelDescription/1.0.0" version="1.0">
  <UnitDefinitions>
    <Unit name="N/m"><BaseUnit kg="1" s="-2"/></Unit>
    <Unit name="N.m/m"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="rad/s"><BaseUnit s="-1" rad="1"/></Unit>
  </UnitDefinitions>
  <VariableGroups>
    <LinearMechanicalPort name="linear_mechanical_port">
      <Force name="force">
        <Variable ref="force.sway.total" unit="N/m"/>
        <Variable ref="force.heave.total" unit="N/m"/>
      </Force>
      <LinearVelocity name="linear_velocity">
        <Variable ref="input.sway.velocity" unit="m/s"/>
        <Variable ref="input.heave.velocity" unit="m/s"/>
      </LinearVelocity>
    </LinearMechanicalPort>
    <AngularMechanicalPort name="angular_mechanical_port">
      <Torque name="torque">
        <Variable ref="force.roll.total" unit="N.m/m"/>
      </Torque>
      <AngularVelocity name="angular_velocity">
        <Variable ref="input.roll.velocity" unit="rad/s"/>
      </AngularVelocity>
    </AngularMechanicalPort>
  </VariableGroups>
</OspModelDescription>
