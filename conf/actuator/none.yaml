# No actuator nonlinearity: u enters the plant directly (§5.4: "we will not consider the
# influence of saturation input").
module: ailc_cli.components.actuators.none   # the module of its equations
