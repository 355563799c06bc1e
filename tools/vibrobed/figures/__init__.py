"""The figures of an archive, one module each, for any campaign's axes:
delta_z (Δz against an axis, a panel per another), flow (flow field and I),
series (surface levels at every strobe), snapshot (one frame of one case).
Each has make_figure(s)(archive, ...) returning matplotlib figures and a
main(argv) behind `vibrobed-plot KIND`."""
