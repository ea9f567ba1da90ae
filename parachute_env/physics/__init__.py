"""Rod-cord-cargo mechanics: elastica, canopy geometry, static model, two-body dynamics."""
