target_sources(tangible_core PRIVATE
)
