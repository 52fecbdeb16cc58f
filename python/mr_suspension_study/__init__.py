"""The ride study of `cargo fmu ride` on Dask: the same study files, the same coupling of Road.fmu
into QuarterCar.fmu (through fmpy), the same CSV."""
