"""Drawing: figures laid out as the reports want them (fixed margins, plain tick labels,
the layout checked after drawing), below the stages that draw and the report that files
them. matplotlib is imported only inside the functions that draw."""
